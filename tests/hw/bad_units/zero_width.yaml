# Bad unit file: a projector zero pixels wide.
# expect: 7 | key 'projectors[0].width' | an integer 1 to 16384
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 0, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
