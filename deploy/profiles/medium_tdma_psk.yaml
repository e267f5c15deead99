# WHOI Micro-Modem, coherent PSK at 5400 bit/s, on ONE shared channel with TDMA.
# WHOI's own figure for a PSK packet (rate 6): a 2.95 s packet inside a 3.25 s signal, i.e.
# the time on the air exceeds payload / rate by a 0.3 s probe and synchronisation overhead; a
# 32-byte position frame at 5400 bit/s then takes 0.3 s + 256 / 5400 s = 0.35 s.
# MAC: Goby3 fixed decentralised TDMA, one slot per vehicle, airtime + guard.
# Physics: the whoi_psk5400 preset's block (QPSK for the modem's PSK); ns-3 UAN's QPSK 5 kbps
# mode uses 25 kHz and a 5 kHz band.
# ASSUMPTIONS: 500 m guard range, source level 185 dB, 100 ms processing latency.
name: medium_tdma_psk
description: shared channel, WHOI PSK 5400 bps (0.35 s frames), TDMA one slot per vehicle
latency_ms: 100           # assumption
propagation: true
sound_speed_mps: 1500
modem:
  bit_rate_bps: 5400      # WHOI Micro-Modem, fastest PSK rate
  packet_bytes: 32
loss:
  model: none
physics:
  source_level_db: 185    # assumption
  frequency_khz: 25       # ns-3 UAN QPSK mode
  bandwidth_khz: 5        # ns-3 UAN QPSK mode
  spreading_k: 1.5
  shipping: 0.5
  wind_mps: 0
  modulation: qpsk
medium:
  mode: physics
  preamble_ms: 300        # WHOI: 3.25 s signal for a 2.95 s packet
  transmit_during_reception: abort
  detection_threshold_db: 10
  sinr_threshold_db: 10
mac:
  type: tdma
  guard_range_m: 500      # assumption
