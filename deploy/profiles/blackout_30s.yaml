# A 30 s total outage (e.g. a vehicle behind a thermocline or an obstacle), otherwise a clean
# EvoLogics-class link (docs/design.md: about 0.5 s for 32 bytes, half-duplex). The window starts at
# t = 60 s, after the 30 s start-up transient the metrics exclude (scenario metrics.transient_s),
# so the recovery time after t = 90 s can be measured. Window times are ASSUMPTIONS.
name: blackout_30s
description: clean link with a total blackout for t in [60 s, 90 s)
latency_ms: 50
propagation: true
sound_speed_mps: 1500
jitter:
  model: none
modem:
  bit_rate_bps: 512
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1
loss:
  model: none
blackouts:
  - {start_s: 60, end_s: 90}
