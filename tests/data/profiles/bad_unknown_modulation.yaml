# Fixture: a modulation the physics model does not know.
name: bad_unknown_modulation
modem:
  bit_rate_bps: 80
physics:
  source_level_db: 185
  frequency_khz: 25
  bandwidth_khz: 4
  modulation: ofdm
