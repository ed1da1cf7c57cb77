# Only what this deployment changes. Every parameter, its default, unit and range is the node's
# PARAMS list (prehensile_push/nodes/trajectory_planner.py); `ros2 param describe` shows them.
# test/nodes/test_config_files.py checks that each key here is declared, in range, not a default.
/**/trajectory_planner:  # any namespace (a stack per arm: /left_arm/trajectory_planner)
  ros__parameters: {}
