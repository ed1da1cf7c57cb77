state_estimator:
  ros__parameters:
    rate_hz: 100.0
    filter_gamma_per_s: 30.0                 # [1/s]; thesis 5.1 used 3, which lags a pivoting rod by degrees
    measurement_variance_m2: 2.0e-05         # w [m²] at the reference force
    process_noise_static_m2_per_s: 2.0e-07   # q [m²/s] (while estimating and holding)
    process_noise_kinematic_m2_per_s: 1.0e-06
    initial_variance_m2: 0.01                # σ₀ [m²]
    initial_r_x_m: 0.0                       # [m]
    initial_r_x_random_m: 0.16               # [m] random initial guess in ±this, from the seed (thesis 5.2)
    contact_threshold_n: 0.1                 # [N]
    wrench_timeout_s: 0.05
    sensor_to_gripping_point_m: [0.0, 0.0, 0.18]
    sensor_orientation_in_tool_xyzw: [0.5, 0.5, 0.5, 0.5]
