# Bad unit file: a negative camera exposure.
# expect: 14 | key 'cameras[0].exposure_us' | microseconds 0.001 to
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
    exposure_us: -5
