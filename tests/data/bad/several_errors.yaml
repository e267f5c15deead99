# Several independent errors: all must be reported in one go.
name: several
duration_s: -1
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
controller:
  kappa: 0
  colour: blue
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
vehicles:
  - id: 1
  - id: 2
    leader: 7
    offset_m: [8, 8, 0]
