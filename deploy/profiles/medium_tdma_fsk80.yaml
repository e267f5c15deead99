# WHOI Micro-Modem, FH-FSK at 80 bit/s, on ONE shared channel with TDMA (every vehicle's modem
# hears every other; docs/medium/README.md).
# Frame: Micro-Modem rate 0 carries one 32-byte frame (Goby3 acomms, mm_driver.cpp), 256 bit /
# 80 bit/s = 3.2 s of data on the air; half-duplex.
# MAC: Goby3's fixed decentralised TDMA (amac_config.proto: a cycle of {src, slot_seconds}
# slots locked to a time reference), here one slot per vehicle in scenario order, each
# airtime + guard long; with 6 vehicles a cycle of 6 x 3.53 s = 21.2 s, as in the field (one
# vehicle per slot, position maps every ~10 s or more: Stojanovic, Freitag, Leonard & Newman,
# OCEANS 2002).
# Physics: the whoi_fsk80 preset's block (Thorp, k = 1.5 spreading, Stojanovic 2007 noise).
# Reception as ns-3 UAN's PerUmodem / UanPhyGen: lock at 10 dB, frames below 10 dB SINR lost.
# ASSUMPTIONS: no preamble beyond the 3.2 s (Micro-Modem FSK overhead not modelled), 500 m
# guard range (0.33 s: the largest range expected in a compact formation), source level
# 185 dB re uPa @ 1 m, 25 kHz, 4 kHz band, 100 ms processing latency.
name: medium_tdma_fsk80
description: shared channel, WHOI FSK 80 bps (3.2 s frames), TDMA one slot per vehicle
latency_ms: 100           # assumption: DSP + serial hand-over
propagation: true
sound_speed_mps: 1500
modem:
  bit_rate_bps: 80        # WHOI Micro-Modem FSK
  packet_bytes: 32        # Micro-Modem rate 0: one 32-byte frame
loss:
  model: none
physics:
  source_level_db: 185    # assumption
  frequency_khz: 25       # assumption: Micro-Modem band near 25 kHz
  bandwidth_khz: 4        # ns-3 UAN's FH-FSK 80 bps mode: 4 kHz band
  spreading_k: 1.5
  shipping: 0.5
  wind_mps: 0
  modulation: bfsk
medium:
  mode: physics
  preamble_ms: 0          # assumption
  header_bytes: 0
  transmit_delay_ms: 0
  transmit_during_reception: abort   # ns-3 UanPhyGen::SendPacket aborts a reception
  detection_threshold_db: 10         # ns-3 UanPhyGen RxThreshold 10 dB
  sinr_threshold_db: 10              # ns-3 PerUmodem: 0 at >= 10 dB
mac:
  type: tdma
  guard_range_m: 500      # assumption: guard = 500 m / 1500 m/s = 0.33 s
