# Bad unit file: a task released every 0 frames.
# expect: 12 | key 'tasks[1].period_frames' | an integer 1 to 3600
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
tasks:
  - {name: render, period_frames: 1, budget_us: 4000, essential: true}
  - {name: decode, period_frames: 0, budget_us: 2000}
