# A bad day: the slow WHOI FSK modem (docs/design.md: 80 bps, 32-byte frame ~3.2 s on the air,
# half-duplex), losses in bursts (Gilbert-Elliott), heavy-tailed correlated jitter, a
# range-dependent loss table, a noisy sea for the physics model, and some duplicates.
# Burst, jitter, range-table, duplicate and corruption numbers are ASSUMPTIONS picked to stress
# the controller, not measurements. Physics: docs/design.md formulas (Stojanovic 2007, ns-3 UAN)
# with heavy shipping (s = 1) and 10 m/s wind, and a weak 170 dB source (assumption).
name: harsh
description: FSK 80 bps, bursty loss, heavy-tailed jitter, range loss, noisy sea
latency_ms: 200
propagation: true
sound_speed_mps: 1500
jitter:
  model: pareto
  scale_ms: 50            # every packet gets at least 50 ms
  shape: 2.5              # median 50 * 2^(1/2.5) = 66 ms, mean 83 ms, long tail
  correlation: 0.5
modem:
  bit_rate_bps: 80        # docs/design.md: WHOI Micro-Modem FSK
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1
loss:
  model: gilbert_elliott  # stationary P(bad) = 0.05 / (0.05 + 0.25) = 1/6, bursts ~4 packets
  p_good_to_bad: 0.05
  r_bad_to_good: 0.25
  loss_good: 0.05
  loss_bad: 0.9           # mean loss = 5/6 * 0.05 + 1/6 * 0.9 = 19.2 %
range_loss:               # [range_m, loss_probability], linear in between, clamped at the ends
  - [0, 0.0]
  - [500, 0.05]
  - [2000, 0.3]
  - [4000, 1.0]
duplicate:
  probability: 0.01
  delay_ms: 500
corrupt_probability: 0.02
physics:
  source_level_db: 170    # assumption: a weak source
  frequency_khz: 25
  bandwidth_khz: 4
  spreading_k: 1.5
  shipping: 1.0
  wind_mps: 10
  modulation: bfsk
