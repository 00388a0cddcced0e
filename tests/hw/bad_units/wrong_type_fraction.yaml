# Bad unit file: a fraction where an integer belongs.
# expect: 5 | key 'timing.slots_per_frame' | an integer 1 to 64
name: bad
timing:
  slots_per_frame: 23.5
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
