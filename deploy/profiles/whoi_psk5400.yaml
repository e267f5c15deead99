# WHOI Micro-Modem, coherent PSK at 5400 bit/s (the fast end of its range).
# From docs/design.md's summary of the WHOI Micro-Modem data sheet: 80 bps FSK to 5400 bps PSK,
# half-duplex. A 32-byte position frame then takes 256 / 5400 = 47 ms on the air.
# Physics block: docs/design.md formulas (Stojanovic 2007, ns-3 UAN); QPSK stands in for the
# modem's PSK (coherent; same BER per bit as BPSK under Gray coding).
# ASSUMPTIONS (not in docs/design.md): source level 185 dB re uPa @ 1 m, 25 kHz carrier, 5 kHz
# band, 100 ms processing latency, one frame of transmit buffer.
name: whoi_psk5400
description: WHOI Micro-Modem PSK 5400 bps, 32-byte frame (47 ms airtime), half-duplex
latency_ms: 100           # assumption
propagation: true
sound_speed_mps: 1500
jitter:
  model: uniform          # assumption
  min_ms: 0
  max_ms: 20
modem:
  bit_rate_bps: 5400      # docs/design.md: up to 5400 bps PSK
  packet_bytes: 32
  half_duplex: true
  queue_limit: 1          # assumption
loss:
  model: none
physics:
  source_level_db: 185    # assumption
  frequency_khz: 25       # assumption
  bandwidth_khz: 5        # assumption
  spreading_k: 1.5
  shipping: 0.5
  wind_mps: 0
  modulation: qpsk
