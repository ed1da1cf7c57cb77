# Thesis 5.2: estimation only — rigid grasp (120 N), f_y = 0.75 N, l = 16 cm, random initial guess in ±16 cm.
name: estimate_theta_0
object: {length_m: 0.30, material: wood}
surface: {mu: 0.21}
initial: {l_m: 0.16, theta_deg: 0.0}
goal: {l_m: null, theta_deg: null}
primitive: none
seed: 1
timeout_s: 20
