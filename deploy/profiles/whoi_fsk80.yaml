# WHOI Micro-Modem, FH-FSK at 80 bit/s.
# From docs/design.md's summary of the WHOI Micro-Modem data sheet: 80 bps FSK, a 32-byte frame
# spends about 3.2 s on the air (256 bit / 80 bit/s = 3.2 s), half-duplex.
# Physics block: Thorp absorption, k = 1.5 spreading and the Stojanovic (2007) / ns-3 UAN
# noise model (docs/design.md formulas); the modulation is non-coherent FSK.
# ASSUMPTIONS (not in docs/design.md; typical published values, change them for a given unit):
# source level 185 dB re uPa @ 1 m, 25 kHz carrier, 4 kHz receiver band, 100 ms of modem
# processing latency, one frame of transmit buffer.
name: whoi_fsk80
description: WHOI Micro-Modem FSK 80 bps, 32-byte frame (3.2 s airtime), half-duplex
latency_ms: 100           # assumption: DSP + serial hand-over
propagation: true
sound_speed_mps: 1500
jitter:
  model: uniform          # assumption: detection / synchronisation spread
  min_ms: 0
  max_ms: 50
modem:
  bit_rate_bps: 80        # docs/design.md: WHOI Micro-Modem 80 bps FSK
  packet_bytes: 32        # docs/design.md: 32-byte frame, ~3.2 s on the air
  half_duplex: true
  queue_limit: 1          # assumption: one frame may wait while the modem is on the air
loss:
  model: none             # losses come from the physics model below
physics:
  source_level_db: 185    # assumption
  frequency_khz: 25       # assumption: Micro-Modem band centred near 25 kHz
  bandwidth_khz: 4        # assumption
  spreading_k: 1.5        # docs/design.md: "practical" spreading
  shipping: 0.5           # moderate shipping (docs/design.md's noise example)
  wind_mps: 0
  modulation: bfsk
