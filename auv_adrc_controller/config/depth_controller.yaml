# depth_controller node (auv_adrc_controller): the depth loop. A design value (gain, bandwidth, TD parameter, limit) is auto or a number; the value in effect is on /diagnostics (in_effect.<name>: value (set|tuned|derived)).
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
    # structure (design choice)
    structure: cascade
    # b0_pitch [(rad/s^2)/rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [-100, -1e-06], used as given; in effect: /diagnostics in_effect.b0_pitch
    b0_pitch: auto
    # b0_depth [(m/s)/rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [-10, -0.001], used as given; in effect: /diagnostics in_effect.b0_depth
    b0_depth: auto
    # b0_depth3 [(m/s^3)/rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [1e-06, 1000], used as given; in effect: /diagnostics in_effect.b0_depth3
    b0_depth3: auto
    # omega_c [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.omega_c
    omega_c: auto
    # omega_o [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.omega_o
    omega_o: auto
    # omega_c_pitch [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.omega_c_pitch
    omega_c_pitch: auto
    # omega_o_pitch [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.omega_o_pitch
    omega_o_pitch: auto
    # td_r [m/s^2]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [1e-06, 1000], used as given; in effect: /diagnostics in_effect.td_r
    td_r: auto
    # td_omega [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.td_omega
    td_omega: auto
    # td_h0 [s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.td_h0
    td_h0: auto
    # theta_max [rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 1.39626], used as given; in effect: /diagnostics in_effect.theta_max
    theta_max: auto
    # surface_depth [m]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0, 10], used as given; in effect: /diagnostics in_effect.surface_depth
    surface_depth: auto
    # u_max [rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 1.5708], used as given; in effect: /diagnostics in_effect.u_max
    u_max: auto
    # rate_limit [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.rate_limit
    rate_limit: auto
    # pid.kpz [rad/m]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0, 100], used as given; in effect: /diagnostics in_effect.pid.kpz
    pid.kpz: auto
    # pid.tz [s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 10000], used as given; in effect: /diagnostics in_effect.pid.tz
    pid.tz: auto
    # pid.kp_theta [rad/rad]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0, 1000], used as given; in effect: /diagnostics in_effect.pid.kp_theta
    pid.kp_theta: auto
    # pid.kd_theta [s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0, 1000], used as given; in effect: /diagnostics in_effect.pid.kd_theta
    pid.kd_theta: auto
    # pid.ki_theta [1/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0, 1000], used as given; in effect: /diagnostics in_effect.pid.ki_theta
    pid.ki_theta: auto
    # pid.w_dz [rad/s]: auto = the family's tuned value (config/tuned_gains.yaml, at u0 = 1.5 m/s) where there is one, else derived from the decoupled model at u0; or a number in [0.001, 100], used as given; in effect: /diagnostics in_effect.pid.w_dz
    pid.w_dz: auto
