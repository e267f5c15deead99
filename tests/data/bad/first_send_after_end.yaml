# The first sample would come after the run has ended.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
communication: {mode: sampled, rate_hz: 10, first_send_s: 75}
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
