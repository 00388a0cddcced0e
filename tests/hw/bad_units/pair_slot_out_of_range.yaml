# Bad unit file: the pair's complement would fall off the frame.
# expect: 6 | key 'plan.pair_slot' | an integer 0 to 22
name: bad
plan:
  kind: hidden
  pair_slot: 23
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
