# A 2.2 m/s mission: faster than the autopilot commands with its catch-up margin.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1.76, 1.32, 0]}
actuators: {model: propeller_fins}
controller:
  law: autopilot
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
