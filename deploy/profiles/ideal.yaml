# The ideal channel: every sample arrives at the instant it is sent, none is lost.
# No propagation delay either: this is the reference against which every degraded profile is
# compared, and what the paper's continuous-time analysis presumes (Bian & Xiang 2019).
# Keys and their meaning: see common/channel/link_profile.hpp.
name: ideal
description: instantaneous, lossless, no propagation delay
latency_ms: 0
propagation: false
jitter:
  model: none
loss:
  model: none
