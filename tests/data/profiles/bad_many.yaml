# Fixture: several problems at once; all of them must be reported together.
name: bad_many
latency_ms: -1
reorder: maybe
jitter:
  model: uniform
  min_ms: 80
  max_ms: 20
  sd_ms: 5
  correlation: 1.0
loss:
  model: gilbert_elliott
  r_bad_to_good: 0.2
  probability: 0.1
range_loss:
  - [100, 0.1]
  - [50, 0.2]
  - [200, 1.2]
  - 300
duplicate:
  probability: 0.1
  delay_ms: -3
physics:
  source_level_db: 185
  frequency_khz: 0
  bandwidth_khz: 4
  modulation: bfsk
colour: blue
