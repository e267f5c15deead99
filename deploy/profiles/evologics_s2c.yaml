# EvoLogics S2C modem (R 18/34 class).
# From docs/design.md's summary of the EvoLogics data sheet: about 0.5 s on the air for 32 bytes,
# i.e. an effective 256 bit / 0.5 s = 512 bit/s for a position frame (acquisition preamble and
# framing included), half-duplex.
# Physics block: docs/design.md formulas (Stojanovic 2007, ns-3 UAN); S2C (sweep-spread carrier)
# is proprietary, coherent BPSK at the effective bit rate stands in for it.
# ASSUMPTIONS (not in docs/design.md): 18-34 kHz band (26 kHz centre, 16 kHz wide), source level
# 180 dB re uPa @ 1 m, 50 ms processing latency, one frame of transmit buffer.
name: evologics_s2c
description: EvoLogics S2C, 32 bytes in about 0.5 s, half-duplex
latency_ms: 50            # assumption
propagation: true
sound_speed_mps: 1500
jitter:
  model: uniform          # assumption
  min_ms: 0
  max_ms: 20
modem:
  bit_rate_bps: 512       # docs/design.md: ~0.5 s for 32 bytes
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1          # assumption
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
