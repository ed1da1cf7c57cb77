# Thesis 5.3.2: pivoting P1 to −60° (wood rod, f_y = 0.75 N, N in 5–120 N).
name: p1_to_minus60
object: {length_m: 0.30, material: wood}
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: -20.0}
goal: {l_m: null, theta_deg: -60.0}
primitive: P1
seed: 1
timeout_s: 40
