# Bad unit file: a trigger line without its chip.
# expect: 15 | key 'cameras[0].trigger_line' | a GPIO line CHIP:OFFSET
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
    exposure_us: 500
    trigger_line: gpio22
