# Bad unit file: a V4L2 camera named without its /dev path.
# expect: 13 | key 'cameras[0].device' | a V4L2 device path
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - name: cam0
    width: 1280
    height: 1024
    backend: v4l2
    device: video0
    max_fps: 150
    exposure_us: 500
