# A 1.118 m/s mission: below the speed at which the REMUS 100 keeps its depth.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1, 0.5, 0]}
actuators: {model: propeller_fins}
controller:
  law: autopilot
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
