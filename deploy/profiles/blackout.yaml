# A total blackout for as long as it is applied (a schedule step or `auvsim link set`):
# every packet lost. Unlike blackout_30s.yaml, whose window is fixed in sim time, this one is
# timed by whoever applies it.
name: blackout
description: every packet lost while applied
latency_ms: 0
propagation: false
loss:
  model: bernoulli
  probability: 1.0
