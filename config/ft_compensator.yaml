ft_compensator:
  ros__parameters:
    calibration: startup          # startup | stored
    calibration_tilt_deg: 10.0    # [deg]
    calibration_move_s: 0.6       # [s] smooth turn to each pose
    calibration_settle_s: 0.4     # [s]
    calibration_average_s: 0.3    # [s]
    # stored calibration (used with calibration: stored; the start-up fit logs these values)
    force_bias_n: [0.0, 0.0, 0.0]
    torque_bias_nm: [0.0, 0.0, 0.0]
    payload_mass_kg: 0.0
    payload_com_m: [0.0, 0.0, 0.0]
    sensor_to_gripping_point_m: [0.0, 0.0, 0.18]
    sensor_orientation_in_tool_xyzw: [0.5, 0.5, 0.5, 0.5]
