# Thesis 5.4.1: during P1 (l = 15.6 cm, θ_d = −45°) the rod tip is pushed back for half a second;
# tracking continues and the goal is still reached.
name: p1_perturbation
object: {length_m: 0.30, material: wood}
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: -20.0}
goal: {l_m: null, theta_deg: -45.0}
primitive: P1
perturbations:
# 1.3 N for 0.5 s pushes the rod back from about −31° to −20°, its start, as the thesis's user did
# (seed 1, measured); 0.6 N moved it 0.0°, 1.0 N 4.4°, 2.0 N turned it over (115°).
  - {t_s: 12.0, duration_s: 0.5, force_n: [1.3, 0.0, 0.0]}   # along +x̂: against the pivot (P1 runs 10.7–19 s)
seed: 1
timeout_s: 40
