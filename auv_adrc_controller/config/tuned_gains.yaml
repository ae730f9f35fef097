# Tuned controller defaults: controller family -> loop -> flat loop parameters
# (the names of auv_adrc_controller.runtime.loop_parameters(kind); build with
# build_loop(kind, tuned_overrides(family, kind))). GENERATED, do not edit by hand.
# Regenerate with:
#   python -m auv_bringup_scripts.sim.tuning --out auv_adrc_controller/config/tuned_gains.yaml
# Procedure: auv_bringup_scripts.sim.tuning (Nelder-Mead, 120 closed-loop runs per
# family and loop, backend 'fast', nominal model, noise-free, no current; cost
# J = IAE + w_tv*TV(actuator) + w_os*overshoot_pct, weights per loop:
#   {'speed': {'w_tv': 0.002, 'w_os': 0.05}, 'heading': {'w_tv': 2.0, 'w_os': 0.1}, 'depth': {'w_tv': 20.0, 'w_os': 2.0}}
# Total tuning time 166 s. Costs (start = derived default -> tuned) per entry.
# conditions: what the gains were tuned in, as data (build_loop takes the tuned values
# only at this u0; runtime.tuned_conditions reads it).
conditions:
  u0: 1.5
  model: nominal
  backend: fast
  budget: 120
  weights:
    speed: {w_tv: 0.002, w_os: 0.05}
    heading: {w_tv: 2.0, w_os: 0.1}
    depth: {w_tv: 20.0, w_os: 2.0}
  scenarios: {speed: tune_speed, heading: tune_heading, depth: tune_depth}
  environment: noise-free, no current
adrc_improved:
  # J 6.9161 -> 5.8096 (IAE 5.092, TV 359, overshoot 0 %), 120 runs
  speed:
    controller: adrc
    td: improved
    eso: linear
    law: linear
    omega_c: 0.46147403261160175
    omega_o: 9.197308863256936
    td_omega: 1.00589489834765
    td_r: 0.038006559509716986
  # J 6.8545 -> 5.652 (IAE 3.848, TV 0.8955, overshoot 0.125 %), 120 runs
  heading:
    controller: adrc
    td: improved
    eso: linear
    law: linear
    omega_c: 1.0396095084292696
    omega_o: 20.79219016858539
    td_omega: 0.7067991614594266
    td_r: 0.2131936032288682
  # J 168.51 -> 151.13 (IAE 139, TV 0.5935, overshoot 0.122 %), 120 runs
  depth:
    controller: adrc
    td: improved
    eso: linear
    law: linear
    omega_c: 0.2334820892138549
    omega_c_pitch: 1.4895745687408402
    omega_o: 1.5070270119112454
    omega_o_pitch: 7.852527934144028
    td_omega: 0.6117289555540685
    td_r: 0.19162089284617595
adrc_fhan:
  # J 6.9156 -> 5.7365 (IAE 4.734, TV 501.4, overshoot 0 %), 84 runs
  speed:
    controller: adrc
    td: fhan
    eso: linear
    law: linear
    omega_c: 0.42531251726166003
    omega_o: 8.5062503452332
    td_h0: 0.8067378714507666
    td_r: 0.24999999999999997
  # J 7.3955 -> 5.707 (IAE 3.893, TV 0.8999, overshoot 0.139 %), 120 runs
  heading:
    controller: adrc
    td: fhan
    eso: linear
    law: linear
    omega_c: 0.9785003599305483
    omega_o: 7.659603353243218
    td_h0: 1.486028787978878
    td_r: 0.47956575838083276
  # J 168.05 -> 151.1 (IAE 139.3, TV 0.5792, overshoot 0.101 %), 120 runs
  depth:
    controller: adrc
    td: fhan
    eso: linear
    law: linear
    omega_c: 0.22972072543297287
    omega_c_pitch: 1.4216058052236082
    omega_o: 4.350296339659682
    omega_o_pitch: 7.8714698915176555
    td_h0: 1.7666890447391403
    td_r: 0.19927047952102706
ladrc:
  # J 6.9175 -> 5.668 (IAE 4.988, TV 340.2, overshoot 0 %), 103 runs
  speed:
    controller: adrc
    td: linear
    eso: linear
    law: linear
    omega_c: 0.42709848237262177
    omega_o: 0.8541969647452435
    td_omega: 1.2395600050381768
  # J 8.1241 -> 5.6412 (IAE 3.796, TV 0.9137, overshoot 0.178 %), 96 runs
  heading:
    controller: adrc
    td: linear
    eso: linear
    law: linear
    omega_c: 1.0003291599482633
    omega_o: 20.006583198965266
    td_omega: 0.6918406962344799
  # J 152.5 -> 150.9 (IAE 138.6, TV 0.6023, overshoot 0.116 %), 120 runs
  depth:
    controller: adrc
    td: linear
    eso: linear
    law: linear
    omega_c: 0.22057894680761583
    omega_c_pitch: 1.3632416076737173
    omega_o: 2.83701734952965
    omega_o_pitch: 8.860172314462632
    td_omega: 0.25921507028839513
pid:
  # J 5.7497 -> 5.5781 (IAE 4.738, TV 420.2, overshoot 0 %), 55 runs
  speed:
    controller: pid
    b0: 0.0009272877641186933
    pid_omega: 0.41433987837677977
  # J 10.059 -> 6.6844 (IAE 3.321, TV 1.462, overshoot 4.4 %), 120 runs
  heading:
    controller: pid
    pid_d: 0.30501289673897425
    pid_m: 1.6782648795368231
    pid_omega: 1.814466303247514
  # J 173.82 -> 140.14 (IAE 129.4, TV 0.5351, overshoot 0 %), 120 runs
  depth:
    controller: pid
    pid.kd_theta: 3.4820016466646684
    pid.ki_theta: 0.7029696419630808
    pid.kp_theta: 1.2062316685365635
    pid.kpz: 0.1869161140187321
    pid.tz: 76.44173672569701
    pid.w_dz: 0.33533437821575085
