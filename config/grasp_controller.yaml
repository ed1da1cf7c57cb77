grasp_controller:
  ros__parameters:
    rate_hz: 50.0
    filter_gamma_per_s: 3.0       # [1/s]
    estimate_timeout_s: 0.1
    wrench_timeout_s: 0.05
    sensor_to_gripping_point_m: [0.0, 0.0, 0.18]
    sensor_orientation_in_tool_xyzw: [0.5, 0.5, 0.5, 0.5]
    # per-primitive gains default to the thesis's Table 5.1, e.g.
    # P1: {k_p: 300.0, k_i: 750.0, n_min_n: 5.0, n_max_n: 120.0, beta_per_s: 0.75}
