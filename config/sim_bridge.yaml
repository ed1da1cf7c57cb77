# Only what this deployment changes. Every parameter, its default, unit and range is the node's
# PARAMS list (sim_bridge/node.py); `ros2 param describe` shows them.
# test/nodes/test_config_files.py checks that each key here is declared, in range, not a default.
/**/sim_bridge:  # any namespace (a stack per arm: /left_arm/sim_bridge)
  ros__parameters: {}
