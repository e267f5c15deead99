# EvoLogics S2C (R 18/34 class) on ONE shared channel with carrier sense (CSMA).
# docs/design.md's summary of the EvoLogics data sheet: about 0.5 s on the air for 32 bytes
# (an effective 512 bit/s for a position frame, acquisition and framing included), half-duplex.
# MAC: listen before talk as ns-3 UanMacCw (carrier sense at 10 dB) and UnetStack's default
# CSMA: a busy channel defers the frame by a uniform backoff; a pause after each frame.
# Physics: the evologics_s2c preset's block (coherent BPSK stands in for sweep-spread carrier).
# ASSUMPTIONS: backoff uniform in (0, 1 s], mean pause 1 s, 18-34 kHz band, source level
# 180 dB, 50 ms latency.
name: medium_csma_evologics
description: shared channel, EvoLogics S2C (0.5 s frames), CSMA with random backoff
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
  type: csma
  sense_threshold_db: 10  # ns-3 UanMacCw: carrier sense at 10 dB
  backoff_max_s: 1.0      # assumption
  mean_gap_s: 1.0         # assumption
