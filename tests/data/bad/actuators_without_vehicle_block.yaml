# The fin model needs the vehicle file's actuators block, which this vehicle lacks.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../good/remus100_no_actuators.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
actuators:
  model: propeller_fins
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
