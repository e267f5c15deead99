# Fixture: a YAML syntax error (an unclosed flow map).
name: bad_syntax
jitter: {model: uniform, min_ms: 0, max_ms: 50
loss:
  model: none
