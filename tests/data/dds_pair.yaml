# A tiny scenario for the DDS integration tests: a leader (1) and two followers (2 listens to
# 1, 3 listens to 2), i.e. the directed links 1 -> 2 and 2 -> 3.
name: dds_pair
seed: 7
duration_s: 5
step_ms: 10
record_hz: 10
vehicle_file: ../../deploy/vehicles/remus100.yaml

leader_trajectory:
  type: line
  origin_m: [0, 0, 5]
  velocity_mps: [1, 0.5, 0]

communication:
  mode: sampled
  rate_hz: 10
  link_profile: ideal

vehicles:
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

metrics:
  transient_s: 1
  settle_threshold_m: 0.5
  tolerance_m: 1.0
