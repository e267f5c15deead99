# Ids are 1..65535 (16 bits in the messages).
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
vehicles:
  - id: 1
  - id: 70000
    leader: 1
    offset_m: [8, 8, 0]
