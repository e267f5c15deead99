# Test profile for the per-sample event log: every fate at a useful rate. A 2560 bps
# half-duplex modem has a 32-byte frame on the air for 0.1 s, so at a 20 Hz exchange about
# half of the samples find it busy (queue_overflow); of those sent, 10 % are lost at random
# and 5 % corrupted; 5 % of the delivered ones arrive twice. Not a realistic channel.
name: event_mix
description: test profile - modem busy, random loss, corruption, duplicates, jitter
latency_ms: 100
propagation: true
sound_speed_mps: 1500
jitter:
  model: uniform
  min_ms: 0
  max_ms: 100
modem:
  bit_rate_bps: 2560
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1
loss:
  model: bernoulli
  probability: 0.1
duplicate:
  probability: 0.05
  delay_ms: 200
corrupt_probability: 0.05
