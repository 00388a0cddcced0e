# Bad unit file: a flow list that is never closed (found on the next line).
# expect: 12 | YAML syntax | well-formed YAML
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
viewer:
  position_m: [0, 0, 1.7
  tracked: false
