# A working acoustic link on a calm day: an EvoLogics-class modem (docs/design.md: about 0.5 s on
# the air for 32 bytes, half-duplex), a little jitter, a few percent of lost frames.
# The 5 % Bernoulli loss, 1 % corruption and normal(100 ms, 30 ms) jitter are ASSUMPTIONS
# chosen as a mild, field-like degradation (not figures from docs/design.md); propagation uses
# 1500 m/s (docs/design.md).
name: nominal
description: 512 bps half-duplex modem, 5 % random loss, 1 % corruption, ~100 ms jitter
latency_ms: 50
propagation: true
sound_speed_mps: 1500
jitter:
  model: normal
  mean_ms: 100
  sd_ms: 30
modem:
  bit_rate_bps: 512       # docs/design.md: EvoLogics S2C ~0.5 s for 32 bytes
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1
loss:
  model: bernoulli
  probability: 0.05
corrupt_probability: 0.01
