# Thesis 5.4.2: P1 to −45° with a PLA rod, more slippery at the fingertips (needs ≈ 120 N; wood ≈ 70 N, f_y = 0.75 N, N in 5–120 N).
name: p1_pla_to_minus45
object: {length_m: 0.30, material: pla}
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: -20.0}
goal: {l_m: null, theta_deg: -45.0}
primitive: P1
seed: 1
timeout_s: 40
