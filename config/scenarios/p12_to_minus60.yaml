# Thesis 5.3.3: P1+2 from a positive angle through θ = 0 (P2, sideways 0.5 cm/s) to −60° (P1).
name: p12_to_minus60
object: {length_m: 0.30, material: wood}
surface: {mu: 0.21}
initial: {l_m: 0.156, theta_deg: 5.0}
goal: {l_m: null, theta_deg: -60.0}
primitive: P1+2
seed: 1
timeout_s: 40
