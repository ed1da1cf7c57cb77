# Thesis 5.3.1: sliding S to l_d = 6 cm (f_d,y = 4 N, ẏ_d = −4 cm/s, N in 1–50 N, gripper at 45°).
name: s_to_6cm
object: {length_m: 0.30, material: wood}  # the round rod, as every scenario (README "Known limits")
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: 0.0, gripper_vs_normal_deg: 45.0}  # Table 5.1
goal: {l_m: 0.06, theta_deg: null}
primitive: S
seed: 1
timeout_s: 40
