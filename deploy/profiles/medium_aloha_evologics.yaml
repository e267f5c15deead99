# EvoLogics S2C (R 18/34 class) on ONE shared channel with pure ALOHA (no schedule).
# docs/design.md's summary of the EvoLogics data sheet: about 0.5 s on the air for 32 bytes
# (an effective 512 bit/s for a position frame, acquisition and framing included), half-duplex.
# MAC: pure ALOHA as ns-3 UanMacAloha (no queue, a packet offered while the modem is on the air
# is refused), plus an exponential pause after each frame so vehicles do not saturate the
# channel back to back (Abramson 1970: throughput peaks at G = 0.5, S = 1/2e).
# Physics: the evologics_s2c preset's block (coherent BPSK stands in for sweep-spread carrier).
# ASSUMPTIONS: a mean pause of 2 s (offered load per vehicle about 0.5 / 2.5 = 0.2 frames per
# airtime), 18-34 kHz band, source level 180 dB, 50 ms latency.
name: medium_aloha_evologics
description: shared channel, EvoLogics S2C (0.5 s frames), pure ALOHA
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
  type: aloha
  mean_gap_s: 2.0         # assumption: exponential pause after each frame
