# A circle direction must be +1 or -1.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory:
  type: circle
  center_m: [0, 0, 5]
  radius_m: 20
  speed_mps: 1
  direction: 2
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
