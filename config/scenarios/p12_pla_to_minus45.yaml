# Thesis 5.4.2: P1+2 to −45° (as 5.3.3) with a PLA rod, more slippery at the fingertips (the thesis:
# ≈ 120 N where wood needs ≈ 70 N at f_y = 0.75 N; N in 5–120 N). Compare with p12_to_minus45.
name: p12_pla_to_minus45
object: {length_m: 0.30, material: pla}
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: 5.0}
goal: {l_m: null, theta_deg: -45.0}
primitive: P1+2
seed: 1
timeout_s: 40
