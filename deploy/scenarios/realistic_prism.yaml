# prism_forward.yaml (Bian & Xiang 2019, Section IV: offsets, starts, a straight line) on the
# REMUS 100's real actuators: the autopilot's [tauX, tauM, tauN] is allocated to the propeller
# and the fins (limits, thrust response and fin rates from deploy/vehicles/remus100.yaml,
# Prestero 2001). The line is flown at 1.5 m/s, the REMUS 100's cruise speed, instead of the
# paper's 1.12 m/s: below 1.35 m/s the vehicle cannot keep its depth on its stern planes
# (docs/realism/). docs/realism/ compares it with the paper's law.
name: realistic_prism
seed: 1
duration_s: 200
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

leader_trajectory:          # eq. (36): X = t, Y = 0.5 t, Z = 5
  type: line
  origin_m: [0, 0, 5]
  velocity_mps: [1.3416407864998738, 0.6708203932499369, 0]  # 1.5 m/s along (2, 1)

communication:
  mode: continuous          # the paper's continuous-time exchange (in-process); distributed
  rate_hz: 100              # runs always sample at rate_hz
  link_profile: ideal

actuators:
  model: propeller_fins     # ideal | saturation | propeller_fins | off

metrics:
  transient_s: 90            # the formation assembles at the catch-up margin (0.5 m/s): 70-80 s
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
