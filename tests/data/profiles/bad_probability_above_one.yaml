# Fixture: a probability above 1.
name: bad_probability_above_one
loss:
  model: bernoulli
  probability: 1.5
