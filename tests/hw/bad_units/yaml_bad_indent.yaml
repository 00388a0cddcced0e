# Bad unit file: a key indented under a scalar.
# expect: 4 | YAML syntax | well-formed YAML
name: bad
  plan: hidden
