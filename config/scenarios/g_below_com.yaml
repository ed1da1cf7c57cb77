# Issue 14, item 2: G where it cannot work. Held at l = 10 cm of the 30 cm rod, 5 cm *below* its
# centre of mass, the loosened rod falls away from hanging; no node knows the rod's length, so
# the first turn is the evidence: once θ̂ has moved 10° the wrong way for 0.06 s the brake clamps
# and the task fails with that reason (core.gravity.TurnAwayWatch), the rod held in the grasp.
name: g_below_com
object: {length_m: 0.30, material: wood}
surface: {mu: 0.21}
initial: {l_m: 0.10, theta_deg: -40.0}
goal: {l_m: null, theta_deg: -15.0}
primitive: G
tolerances: {theta_deg: 1.5}
seed: 1
timeout_s: 120
