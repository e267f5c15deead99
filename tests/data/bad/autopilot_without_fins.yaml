# The autopilot on a vehicle without propeller and fins.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../good/remus100_no_actuators.yaml
leader_trajectory: {type: line, origin_m: [0, 0, 5], velocity_mps: [1.2, 0.9, 0]}
actuators: {model: ideal}
vehicles:
  - id: 1
    controller: {law: autopilot}
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
