# Bad unit file: a controller procam has no limits for.
# expect: 7 | key 'projectors[0].controller' | one of dlpc350, dlpc900, generic
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc3000}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
