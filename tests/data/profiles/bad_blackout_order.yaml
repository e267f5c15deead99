# Fixture: a blackout window that ends before it starts.
name: bad_blackout_order
blackouts:
  - {start_s: 10, end_s: 20}
  - {start_s: 90, end_s: 60}
