# Tuned controller defaults: controller family -> loop -> flat loop parameters
# (the names of auv_adrc_controller.runtime.loop_parameters(kind); build with
# build_loop(kind, tuned_overrides(family, kind))). GENERATED, do not edit by hand.
# Regenerate with:
#   python -m auv_bringup_scripts.sim.tuning --out auv_adrc_controller/config/tuned_gains.yaml
# Procedure: auv_bringup_scripts.sim.tuning (Nelder-Mead, 120 candidates per family and loop,
# backend 'compiled'), noise-aware: each candidate under every entry of conditions.environment,
# costs summed; J = IAE + w_os*overshoot_pct within the actuator budget (the travel of a
# reference PID), charged above it; ADRC depth candidates must pass the start check.
# Total tuning time 274 s. Costs (start = derived default -> tuned) per entry.
# conditions: what the gains were tuned in, as data (build_loop takes the tuned values
# only at this u0; runtime.tuned_conditions reads it).
conditions:
  u0: 1.5
  backend: compiled
  budget: 120
  scenarios: {speed: tune_speed, heading: tune_heading, depth: tune_depth}
  model: 'mismatched: every coefficient x0.75 and x1.25'
  weights:
    speed: {w_tv: 0.0, w_os: 0.05}
    heading: {w_tv: 0.0, w_os: 0.1}
    depth: {w_tv: 0.0, w_os: 2.0}
  environment:
  - noise: {depth: 0.02, attitude: 0.002, rate: 0.002, velocity: 0.01}
    seed: 3
    mismatch: 0.75
    current: {north: -0.2, east: 0.1, gm_sigma: 0.03, gm_tau: 30.0}
  - noise: {depth: 0.02, attitude: 0.002, rate: 0.002, velocity: 0.01}
    seed: 4
    mismatch: 1.25
    current: {north: 0.1, east: -0.2, gm_sigma: 0.03, gm_tau: 30.0}
  observer_ratio: [1.1, 100.0]
  actuator_budget:
    speed: {travel: 784.3454, per_minute: 392.1727, unit: rad/s of shaft speed}
    heading: {travel: 6.0431, per_minute: 3.0215, unit: rad of fin}
    depth: {travel: 6.5441, per_minute: 1.7847, unit: rad of fin}
  budget_from:
    family: pid
    weights:
      speed: {w_tv: 0.002, w_os: 0.05}
      heading: {w_tv: 2.0, w_os: 0.1}
      depth: {w_tv: 20.0, w_os: 2.0}
  budget_penalty: 20.0
  start_check:
    scenario: tune_start
    seeds: [101, 102, 103, 104, 105, 106, 107, 108]
    max_pitch_deg: 3.0
    loops: [depth]
    families: [adrc_fhan, adrc_improved, adrc_rate, ladrc]
adrc_improved:
  # J 16.568 -> 11.982 (IAE 11.98, TV 784.2, overshoot 0.0732 %), 120 candidates
  speed:
    controller: adrc
    td: improved
    eso: linear
    law: linear
    omega_c: 0.35544725829108426
    omega_o: 1.3649632314451863
    td_omega: 1.2071862599926948
    td_r: 0.24999999999999997
  # J 64.538 -> 10.197 (IAE 9.562, TV 6.042, overshoot 4.63 %), 120 candidates
  heading:
    controller: adrc
    td: improved
    eso: linear
    law: linear
    omega_c: 1.0032850368818698
    omega_o: 3.9106151983720703
    td_omega: 0.6299954853474454
    td_r: 0.3226917675362828
  # J 1e+06 -> 9210.9 (IAE 301, TV 16.17, overshoot 0.549 %), 120 candidates
  depth:
    controller: adrc
    td: improved
    eso: linear
    law: linear
    omega_c: 0.15221461340531922
    omega_c_pitch: 2.02804630323998
    omega_o: 1.6704924662189082
    omega_o_pitch: 4.504415379170246
    td_omega: 0.45155604183524767
    td_r: 0.11485429891863057
adrc_fhan:
  # J 16.571 -> 11.981 (IAE 11.98, TV 781.2, overshoot 0 %), 120 candidates
  speed:
    controller: adrc
    td: fhan
    eso: linear
    law: linear
    omega_c: 0.33922214719576294
    omega_o: 1.3477972329160939
    td_h0: 0.8081258973906531
    td_r: 0.24999999999999997
  # J 75.715 -> 10.294 (IAE 9.7, TV 6.043, overshoot 3.77 %), 120 candidates
  heading:
    controller: adrc
    td: fhan
    eso: linear
    law: linear
    omega_c: 1.1150664086382105
    omega_o: 3.537878923108129
    td_h0: 1.6114555351527344
    td_r: 0.2640310496116088
  # J 1e+06 -> 9091.9 (IAE 290.3, TV 16.34, overshoot 1.13 %), 120 candidates
  depth:
    controller: adrc
    td: fhan
    eso: linear
    law: linear
    omega_c: 0.3879688509485573
    omega_c_pitch: 2.191013538495536
    omega_o: 0.6195939007695518
    omega_o_pitch: 4.23561456222945
    td_h0: 3.8829704057064856
    td_r: 0.19999999999999996
ladrc:
  # J 16.575 -> 11.46 (IAE 11.45, TV 784.3, overshoot 0.128 %), 120 candidates
  speed:
    controller: adrc
    td: linear
    eso: linear
    law: linear
    omega_c: 0.3806562704203153
    omega_o: 1.2892427346331512
    td_omega: 1.2395600050381768
  # J 82.615 -> 9.5397 (IAE 8.525, TV 6.042, overshoot 5.58 %), 120 candidates
  heading:
    controller: adrc
    td: linear
    eso: linear
    law: linear
    omega_c: 0.5851516883496612
    omega_o: 4.5838491700720025
    td_omega: 3.9959595372987406
  # J 1e+06 -> 9537.3 (IAE 295.2, TV 16.67, overshoot 1.02 %), 120 candidates
  depth:
    controller: adrc
    td: linear
    eso: linear
    law: linear
    omega_c: 0.4197150930256844
    omega_c_pitch: 2.2379109419836793
    omega_o: 0.6856854023077094
    omega_o_pitch: 4.2366223330547745
    td_omega: 0.21176075297090932
adrc_rate:
  # J 16.344 -> 11.764 (IAE 11.76, TV 778.1, overshoot 0 %), 120 candidates
  speed:
    controller: adrc
    td: improved
    eso: rate_aided
    law: linear
    omega_c: 0.38502572203422614
    omega_o: 1.3377685812555478
    td_omega: 1.2285990983331938
    td_r: 0.24993205295493726
  # J 9.92 -> 7.7746 (IAE 7.538, TV 6.042, overshoot 1.73 %), 120 candidates
  heading:
    controller: adrc
    td: improved
    eso: rate_aided
    law: linear
    omega_c: 1.2011431265447967
    omega_o: 5.244970768811972
    td_omega: 0.746195852813047
    td_r: 0.3978513293659963
  # J 2692.9 -> 328.73 (IAE 322, TV 6.544, overshoot 2.68 %), 120 candidates
  depth:
    controller: adrc
    td: improved
    eso: rate_aided
    law: linear
    omega_c: 0.3548057111082298
    omega_c_pitch: 1.078166136147776
    omega_o: 0.8914793687452207
    omega_o_pitch: 4.5550048280784905
    td_omega: 0.2871033331817842
    td_r: 0.06201111492808191
pid:
  # J 11.817 -> 11.668 (IAE 11.66, TV 783.8, overshoot 0.0584 %), 94 candidates
  speed:
    controller: pid
    b0: 0.0023542077093872725
    pid_omega: 0.426543679221534
  # J 16.983 -> 9.9102 (IAE 7.95, TV 6.04, overshoot 10.8 %), 120 candidates
  heading:
    controller: pid
    pid_d: -0.05427962706244698
    pid_m: 0.47672810743464133
    pid_omega: 1.9237757397466546
  # J 11382 -> 315.81 (IAE 315.8, TV 6.506, overshoot 0 %), 120 candidates
  depth:
    controller: pid
    pid.kd_theta: 1.1419416207052868
    pid.ki_theta: 0.4678592322237005
    pid.kp_theta: 1.115191797219974
    pid.kpz: 0.1412971413516413
    pid.tz: 191.39469838130162
    pid.w_dz: 0.14175888142357562
