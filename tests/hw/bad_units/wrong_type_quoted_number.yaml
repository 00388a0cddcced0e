# Bad unit file: a quoted number is a string.
# expect: 5 | key 'timing.frame_rate_hz' | a number 1 to 1000
name: bad
timing:
  frame_rate_hz: "60"
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
