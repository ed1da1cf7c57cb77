# Issue 14, item 2: gravity sliding GS raises l, which no surface primitive does. A rod 20× the
# wooden one's mass (0.28 kg; object.mass_kg, the simulator's only: the nodes measure the payload
# at the F/T start-up calibration) stands on the table at θ = 0, held at l = 16 cm; the planner
# (auto) finds that only the weight can slide it out, and GS does: the grip carries less than its
# weight, the arm rises, the tip stays on the table, until l = 22 cm.
name: gs_heavy_to_22cm
object: {length_m: 0.30, material: wood, mass_kg: 0.28}
surface: {mu: 0.21}
initial: {l_m: 0.16, theta_deg: 0.0}
goal: {l_m: 0.22, theta_deg: null}
primitive: auto
tolerances: {l_mm: 2.0}
seed: 1
timeout_s: 60
