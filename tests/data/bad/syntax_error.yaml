# A YAML syntax error: an unclosed flow sequence.
name: base
duration_s: 60
step_ms: 10
vehicle_file: x.yaml
vehicles: [1, 2
foo: bar
