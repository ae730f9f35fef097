# auv bringup system file: one REMUS 100 vehicle = the plant + three ADRC loops.
#
#   auv bringup                         # this file, vehicle in the root namespace
#   auv bringup --ns /auv1              # the same vehicle in /auv1
#   auv bringup --vehicles 2            # /auv1 and /auv2, 20 m apart (east)
#   auv bringup --record run.mcap --mission $(find-pkg-share auv_bringup_scripts)/config/missions/demo.yaml
#
# Nodes start in the order listed and stop in reverse (the recorder of --record starts first and
# stops last, so it records everything and closes its file). Every key, with its default, range
# and unit: docs/system_file.md.
defaults:
  respawn: true          # restart a node that crashed (non-zero exit code or signal)
  respawn_delay: 0.2     # s (short: a dead controller leaves its fin neutral after cmd_timeout)
  max_respawns: 3        # restarts before the node is given up
  required: true         # a node given up ends bringup with exit code 1
  ready_timeout: 30.0    # s to appear on the graph and publish its ready_topic
  stop_timeout: 5.0      # s between SIGINT and SIGTERM at shutdown

vehicles:
  spacing: {north: 0.0, east: 20.0, depth: 0.0}   # initial offsets between vehicles [m]

nodes:
  plant:
    package: auv_model
    executable: plant
    params_files:
      - '$(find-pkg-share auv_model)/config/plant.yaml'
    ready_topic: odom
    initial_position: true   # gets initial_north / initial_east / initial_depth with --vehicles
  speed_controller:
    package: auv_adrc_controller
    executable: speed_controller
    params_files:
      - '$(find-pkg-share auv_adrc_controller)/config/speed_controller.yaml'
    ready_topic: actuators/cmd
    ready_match: {name: propeller}   # its own joint, not another loop's
  depth_controller:
    package: auv_adrc_controller
    executable: depth_controller
    params_files:
      - '$(find-pkg-share auv_adrc_controller)/config/depth_controller.yaml'
    ready_topic: actuators/cmd
    ready_match: {name: stern_plane}   # its own joint, not another loop's
  heading_controller:
    package: auv_adrc_controller
    executable: heading_controller
    params_files:
      - '$(find-pkg-share auv_adrc_controller)/config/heading_controller.yaml'
    ready_topic: actuators/cmd
    ready_match: {name: rudder}   # its own joint, not another loop's

recorder:                # used by --record FILE
  package: auv_bringup_scripts
  executable: recorder
  topics: all
  stop_timeout: 10.0

mission_player:          # used by --mission FILE
  package: auv_bringup_scripts
  executable: mission_player

foxglove:                # the live Foxglove view; on with --foxglove [PORT] or enabled: true
  enabled: false
  port: 8765             # ws://localhost:8765 (Foxglove app -> Open connection -> Foxglove WebSocket)
  host: 127.0.0.1        # this machine only; --foxglove-host 0.0.0.0 serves every network (no auth)
