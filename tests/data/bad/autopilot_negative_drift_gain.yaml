# A negative drift integral gain of the autopilot's guidance.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1.2, 0.9, 0]}
actuators: {model: propeller_fins}
controller:
  law: autopilot
  autopilot: {drift_ki: -0.01}
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
