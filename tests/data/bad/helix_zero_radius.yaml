# A helix needs a radius > 0.
name: base
duration_s: 60
step_ms: 10
vehicle_file: ../../../deploy/vehicles/remus100.yaml
leader_trajectory:
  type: helix
  center_m: [0, 0, 5]
  radius_m: 0
  speed_mps: 1
  vertical_rate_mps: 0.05
vehicles:
  - id: 1
  - id: 2
    leader: 1
    offset_m: [8, 8, 0]
