# Only what this deployment changes. Every parameter, its default, unit and range is the node's
# PARAMS list (prehensile_push/nodes/state_estimator.py); `ros2 param describe` shows them.
# test/nodes/test_config_files.py checks that each key here is declared, in range, not a default.
/**/state_estimator:  # any namespace (a stack per arm: /left_arm/state_estimator)
  ros__parameters:
    initial_r_x_random_m: 0.16    # [m] the thesis's protocol (5.2): a random initial guess in ±16 cm
