# What Bian & Xiang (2019) assume of the link: each follower receives its leader's position
# reliably. The paper argues its controller suits "slow information exchange" but gives no
# channel model, so this profile is lossless and low-latency: the only delay is the true
# travel time of sound (range / 1500 m/s, ~0.7 ms per metre, docs/design.md "Modem figures").
# How OFTEN positions are exchanged is not a channel property: it is the scenario's
# communication.rate_hz (a slow exchange is a low rate there, not a lossy link here).
name: paper_assumption
description: lossless, no jitter, acoustic propagation delay only (update rate set by the scenario)
latency_ms: 0
propagation: true
sound_speed_mps: 1500     # nominal sound speed in sea water (docs/design.md)
jitter:
  model: none
loss:
  model: none
