# Bad unit file: 32 slots a frame for a controller that shows 24 planes.
# expect: 5 | key 'timing.slots_per_frame' | at most 24: projector 'lc4500' (dlpc350)
name: bad
timing:
  slots_per_frame: 32
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
