# Bad unit file: a trigger latency whose least exceeds its worst.
# expect: 16 | key 'cameras[0].trigger_latency_max_us' | at least trigger_latency_min_us (50 us)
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
    trigger_latency_min_us: 50
    trigger_latency_max_us: 10
