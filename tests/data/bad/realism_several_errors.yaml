# Three defects, all reported at once.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory: {type: circle, center_m: [0, 0, 5], radius_m: 0, speed_mps: 1}
actuators: {model: fins_only}
navigation: {model: dead_reckoning, bias_sigma_mps: -1}
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
