sim_bridge:
  ros__parameters:
    scenario: ""          # file or name in config/scenarios; "" = default wood rod above the table
    gui: false
    camera_dir: ""        # PNG frames here if set
    camera_period_s: 5.0
