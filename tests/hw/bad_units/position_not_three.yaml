# Bad unit file: a viewer position with two coordinates.
# expect: 11 | key 'viewer.position_m' | a list of 3 numbers
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
viewer:
  position_m: [1.5, 1.5]
