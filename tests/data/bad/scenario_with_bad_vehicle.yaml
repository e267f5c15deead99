# The scenario is fine; its vehicle file has a bad coefficient.
name: base
duration_s: 60
step_ms: 10
vehicle_file: vehicle_bad_coefficient.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
