# Bad unit file: a scanning plan on a unit with no camera.
# expect: 5 | key 'plan.kind' | display: the unit has no camera
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
