# Only what this deployment changes. Every parameter, its default, unit and range is the node's
# PARAMS list (prehensile_push/nodes/grasp_controller.py); `ros2 param describe` shows them.
# test/nodes/test_config_files.py checks that each key here is declared, in range, not a default.
# Per-primitive gains (<P>.k_p, .k_i, .n_min_n, .n_max_n, .beta_per_s) default to the thesis's
# Table 5.1 (core.default_params), e.g. P1: {k_p: 300.0, k_i: 750.0, n_min_n: 5.0, n_max_n: 120.0}.
/**/grasp_controller:  # any namespace (a stack per arm: /left_arm/grasp_controller)
  ros__parameters: {}
