# Fixture: a negative delay.
name: bad_negative_delay
latency_ms: -5
