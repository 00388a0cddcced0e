# Bad unit file: the target's scales are cpu_scale and gpu_scale, not a "speed".
# expect: 8 | key 'target.speed' | one of name, cpu_scale, gpu_scale, source
name: bad
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
target:
  name: a board
  speed: 2
