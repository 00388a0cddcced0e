# Bad unit file: a plan kind procam does not build.
# expect: 5 | key 'plan.kind' | one of display, hidden, fast, calibration
name: bad
plan:
  kind: hidden98
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
