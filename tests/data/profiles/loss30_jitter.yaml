# Test profile whose fates depend only on the sample sequence, not on timing or geometry:
# 30 % Bernoulli loss, 2 % corruption and normal(150 ms, 40 ms) jitter on a 100 ms latency,
# no modem capacity limit, no range terms. A distributed run and the in-process engine with
# the same seed therefore drop exactly the same samples (run_agreement_test).
name: loss30_jitter
description: test profile - 30 % random loss, 2 % corruption, ~250 ms delay, no capacity limit
latency_ms: 100
propagation: false
jitter:
  model: normal
  mean_ms: 150
  sd_ms: 40
loss:
  model: bernoulli
  probability: 0.3
corrupt_probability: 0.02
