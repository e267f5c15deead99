# Waypoints at 1.5 m/s with corners rounded at 15 m radius, otherwise as realistic_circle.
name: realistic_waypoints
seed: 1
duration_s: 300
step_ms: 10
record_hz: 10
vehicle_file: ../vehicles/remus100.yaml

controller:                 # Section IV gains, shared by every vehicle
  rho_x_m: -0.1             # rho = [-delta, 0, 0]: a look-ahead point, vehicles travel forward
  k: 0.5
  h: [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
  xi: 50
  kappa: 0.5
  nu_dot_d: exact           # exact | backward_difference | zero
  lambda: [2, 1, 0.1]
  mu: [2, 1, 0.1]
  K: [50, 45, 40]
  law: autopilot             # paper | autopilot: speed, heading and pitch loops within the
                            # propeller's and fins' reach (common/model/autopilot.hpp)

leader_trajectory:          # a zig-zag of 60 m legs
  type: polyline
  waypoints_m: [[0, 0, 5], [60, 0, 5], [90, 50, 5], [150, 50, 8], [180, 0, 8], [240, 0, 8]]
  speed_mps: 1.5
  turn_radius_m: 15

communication:
  mode: sampled
  rate_hz: 1                # one leader position a second: the acoustic regime
  link_profile: nominal     # deploy/profiles/nominal.yaml

actuators:
  model: propeller_fins     # ideal | saturation | propeller_fins | off

current:                    # NED, in the plant only
  velocity_mps: [0, 0.1, 0]
  gm_sigma_mps: 0.03
  gm_time_constant_s: 120

navigation:
  model: dead_reckoning     # truth | dead_reckoning
  bias_sigma_mps: 0.005     # per vehicle, per horizontal body axis
  noise_mps_rthz: 0.01
  fix_period_s: 100         # a position fix every 100 s
  fix_sigma_m: 1.0
  fix_blend_s: 100          # each fix slides into the estimate over 100 s, not a jump

metrics:
  transient_s: 90            # the formation assembles at the catch-up margin (0.5 m/s)
  settle_threshold_m: 1.0
  tolerance_m: 2.0

vehicles:                   # id 1 = global leader, 2..6 = followers 1..5 (a chain)
  - id: 1
    initial: {position_m: [0, 0, 0]}
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
    initial: {position_m: [0, 1, 0]}
  - id: 3
    leader: 2
    offset_m: [0, -16, 0]
    initial: {position_m: [0, -1, 0]}
  - id: 4
    leader: 3
    offset_m: [0, 0, -3]    # NED: 3 m shallower than its leader
    initial: {position_m: [0, -0.5, 0]}
  - id: 5
    leader: 4
    offset_m: [0, 16, 0]
    initial: {position_m: [0, 1.5, 0]}
  - id: 6
    leader: 5
    offset_m: [-8, -8, 0]
    initial: {position_m: [0, 0.5, 0]}
