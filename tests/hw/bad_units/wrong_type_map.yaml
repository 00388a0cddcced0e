# Bad unit file: a map where a duration belongs.
# expect: 5 | key 'timing.settle_us' | microseconds 0 to 694.444
name: bad
timing:
  settle_us: {value: 20}
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
