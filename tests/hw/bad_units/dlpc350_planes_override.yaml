# Bad unit file: claiming more planes than a 24-bit video frame carries.
# expect: 11 | key 'projectors[0].max_planes_per_frame' | an integer 1 to 24
name: bad
plan:
  kind: hidden
projectors:
  - name: lc4500
    width: 912
    height: 1140
    controller: dlpc350
    max_planes_per_frame: 32
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
