# Fixture: a key the loader does not know (the unit suffix is missing).
name: bad_unknown_key
latency_ms: 10
modem:
  bit_rate: 80
