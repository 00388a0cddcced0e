# Bad unit file: a trigger exposure that cannot fit one 694 us slot.
# expect: 14 | key 'cameras[0].exposure_us' | at most one slot, 694.444 us at 60 Hz with 24 slots
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - name: cam0
    width: 1280
    height: 1024
    backend: sim
    max_fps: 150
    exposure_us: 900
