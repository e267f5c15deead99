# Losses in bursts, everything else mild: a Gilbert-Elliott channel (Gilbert 1960, Elliott
# 1963) that is lossless in the good state and loses every packet in the bad state.
# Stationary P(bad) = p / (p + r) = 0.02 / 0.22 = 9.1 % of packets lost, in bursts of
# 1 / r = 5 packets on average. The numbers are ASSUMPTIONS for stress testing; the modem is
# EvoLogics-class (docs/design.md: about 0.5 s for 32 bytes, half-duplex).
name: burst_loss
description: Gilbert-Elliott bursts, 9.1 % loss in bursts of 5 packets on average
latency_ms: 50
propagation: true
sound_speed_mps: 1500
jitter:
  model: uniform
  min_ms: 0
  max_ms: 50
modem:
  bit_rate_bps: 512
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1
loss:
  model: gilbert_elliott
  p_good_to_bad: 0.02
  r_bad_to_good: 0.2
  loss_good: 0.0
  loss_bad: 1.0
