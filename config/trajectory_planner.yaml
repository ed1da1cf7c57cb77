trajectory_planner:
  ros__parameters:
    rate_hz: 100.0
    primitive: auto               # S | P1 | P2 | P1+2 | auto | none
    sigma_threshold_m2: 5.0e-06   # [m²] (σ of r̂_x; 2.2 mm)
    min_estimation_s: 2.0         # [s] (thesis: about 2 s)
    min_clearance_m: 0.02         # [m]
    surface_mu: 0.21
    tolerance_l_m: 0.002          # [m]
    tolerance_theta_deg: 1.0      # [deg]
    stop_tolerance_l_m: 0.0005    # [m] stop S this close to l_d (the estimate is noisy)
    stop_tolerance_theta_deg: 0.3 # [deg] stop a pivot this close to θ_d
    settle_s: 1.0                 # [s] or when within tolerance and not moving for this long
    stall_timeout_s: 8.0          # [s]
    timeout_s: 120.0              # [s]
