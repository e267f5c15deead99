# prism_forward with a 20 Hz position exchange: at time scale 10 that is 200 samples/s per
# agent, which a 2-core machine relays without saturating (100 Hz x 10 = 6000 samples/s does not).
name: prism_forward_20hz
seed: 1
duration_s: 100
step_ms: 10
record_hz: 10
vehicle_file: ../../deploy/vehicles/remus100.yaml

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

leader_trajectory:          # eq. (36): X = t, Y = 0.5 t, Z = 5
  type: line
  origin_m: [0, 0, 5]
  velocity_mps: [1, 0.5, 0]

communication:
  mode: sampled
  rate_hz: 20
  link_profile: ideal

metrics:
  transient_s: 30
  settle_threshold_m: 1.0   # a pair "settles" when its error stays below this
  tolerance_m: 2.0          # "within tolerance" and the sweep's convergence limit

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
