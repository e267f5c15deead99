# Fixture: an unknown loss model name.
name: bad_unknown_model
loss:
  model: gilbert
  p_good_to_bad: 0.1
