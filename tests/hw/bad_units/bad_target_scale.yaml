# Bad unit file: a CPU scale of 0 would make every computation free on the charged clock.
# expect: 8 | key 'target.cpu_scale' | 0.01
name: bad
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
target:
  name: a board
  cpu_scale: 0
