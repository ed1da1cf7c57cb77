admittance_controller:
  ros__parameters:
    rate_hz: 100.0
    filter_gamma_per_s: 30.0      # [1/s] (the thesis used 3; with the admittance loop that lags into a limit cycle)
    min_clearance_m: 0.02         # [m]
    max_speed_m_per_s: 0.1        # [m/s]
    virtual_mass_kg: 0.0          # [kg]
    wrench_timeout_s: 0.05        # [s]
    planner_timeout_s: 0.5        # [s]
    sensor_to_gripping_point_m: [0.0, 0.0, 0.18]
    sensor_orientation_in_tool_xyzw: [0.5, 0.5, 0.5, 0.5]
