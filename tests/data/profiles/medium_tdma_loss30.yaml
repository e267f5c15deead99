# Test profile: the medium_tdma_evologics preset (one shared channel, TDMA one slot per
# vehicle, 0.5 s frames, 5 s cycle for six vehicles) with 30 % Bernoulli loss on top of every
# pair. TDMA fates depend on the slot table and the geometry, not on when samples reach the
# emulator; the loss on top is a keyed draw per (pair, emission). A distributed run and the
# in-process engine with the same seed therefore give the same fate to every emission at every
# receiver, and carry the same sample in it (run_medium_agreement_test).
name: medium_tdma_loss30
description: test profile - shared medium, TDMA (EvoLogics-class frames), 30 % loss on top
latency_ms: 50
propagation: true
sound_speed_mps: 1500
modem:
  bit_rate_bps: 512
  packet_bytes: 32
loss:
  model: bernoulli
  probability: 0.3
physics:
  source_level_db: 180
  frequency_khz: 26
  bandwidth_khz: 16
  spreading_k: 1.5
  shipping: 0.5
  wind_mps: 0
  modulation: bpsk
medium:
  mode: physics
  transmit_during_reception: abort
  detection_threshold_db: 10
  sinr_threshold_db: 10
mac:
  type: tdma
  guard_range_m: 500
