# EvoLogics S2C (R 18/34 class) on ONE shared channel with TDMA.
# docs/design.md's summary of the EvoLogics data sheet: about 0.5 s on the air for 32 bytes
# (an effective 512 bit/s for a position frame, acquisition and framing included), half-duplex.
# MAC: Goby3 fixed decentralised TDMA, one slot per vehicle, airtime + guard (0.5 + 0.33 s).
# Physics: the evologics_s2c preset's block (coherent BPSK stands in for sweep-spread carrier).
# ASSUMPTIONS: 500 m guard range, 18-34 kHz band, source level 180 dB, 50 ms latency.
name: medium_tdma_evologics
description: shared channel, EvoLogics S2C (0.5 s frames), TDMA one slot per vehicle
latency_ms: 50            # assumption
propagation: true
sound_speed_mps: 1500
modem:
  bit_rate_bps: 512       # docs/design.md: ~0.5 s for 32 bytes
  packet_bytes: 32
loss:
  model: none
physics:
  source_level_db: 180    # assumption
  frequency_khz: 26       # assumption: centre of 18-34 kHz
  bandwidth_khz: 16       # assumption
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
  guard_range_m: 500      # assumption
