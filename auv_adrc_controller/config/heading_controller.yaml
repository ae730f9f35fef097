# heading_controller node (auv_adrc_controller): the heading loop. A design value (gain, bandwidth, TD parameter, limit) is auto or a number; the value in effect is on /diagnostics (in_effect.<name>: value (set|tuned|derived)).
# ROS 2 parameter file (use with --ros-args --params-file FILE); every parameter the node
# declares is listed with its default. Units in brackets; see the node's descriptors.
/**:
  ros__parameters:
    # age of the last odom after which the loop commands neutral and reports ERROR [s]
    state_timeout: 0.5
    # dt used for the first state, which has no predecessor [s]
    nominal_dt: 0.01
    # deepest accepted depth setpoint [m]
    max_depth: 100.0
    # fastest accepted speed setpoint [m/s]; 0 = the vehicle's top speed, the steady speed at the shaft-speed limit (1.57 m/s for the default REMUS 100)
    max_speed: 0.0
    # world frame of odom (header.frame_id), NED
    frame_id: world_ned
    # body frame of odom (child_frame_id), FRD; empty: <namespace>/base_link_frd of the node (base_link_frd in the root namespace)
    child_frame_id: ''
    # controller family: adrc | pid
    controller: adrc
    # ADRC reference tracking differentiator: linear | fhan | improved
    td: improved
    # ADRC extended state observer: linear | nonlinear | rate_aided (also uses the gyro rate q / r in the pitch and heading loops)
    eso: linear
    # ADRC state-error feedback: linear | nlsef
    law: linear
    # operating surge speed at which b0 and the default bandwidths are derived [m/s]
    u0: 1.5
    # Remus100Params YAML for the nominal model the design uses (empty: published REMUS 100 values)
    vehicle_params_file: ''
    # b0 [(rad/s^2)/rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [-100, -1e-06], used as given; in effect: /diagnostics in_effect.b0
    b0: auto
    # omega_c [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.omega_c
    omega_c: auto
    # omega_o [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.omega_o
    omega_o: auto
    # td_r [rad/s^2]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [1e-06, 1000], used as given; in effect: /diagnostics in_effect.td_r
    td_r: auto
    # td_omega [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.td_omega
    td_omega: auto
    # td_h0 [s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.td_h0
    td_h0: auto
    # u_max [rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 1.5708], used as given; in effect: /diagnostics in_effect.u_max
    u_max: auto
    # rate_limit [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.rate_limit
    rate_limit: auto
    # pid_m [s^2]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [1e-06, 10000], used as given; in effect: /diagnostics in_effect.pid_m
    pid_m: auto
    # pid_d [s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [-10000, 10000], used as given; in effect: /diagnostics in_effect.pid_d
    pid_d: auto
    # pid_omega [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.pid_omega
    pid_omega: auto
