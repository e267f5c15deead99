# A negative time constant to blend a position fix in over.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
navigation:
  model: dead_reckoning
  fix_period_s: 50
  fix_blend_s: -5
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
