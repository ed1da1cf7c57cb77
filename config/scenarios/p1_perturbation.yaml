# Thesis 5.4.1: during P1 (l = 15.6 cm, θ_d = −45°) the rod tip is pushed back for half a second;
# tracking continues and the goal is still reached.
name: p1_perturbation
object: {length_m: 0.30, material: wood}
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: -20.0}
goal: {l_m: null, theta_deg: -45.0}
primitive: P1
perturbations:
  - {t_s: 10.0, duration_s: 0.5, force_n: [0.6, 0.0, 0.0]}   # along +x̂: against the pivot (P1 runs 8.6–13 s)
seed: 1
timeout_s: 40
