# Bad unit file: a misspelt key in a camera.
# expect: 15 | key 'cameras[0].exposre_us' | one of name, width, height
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
    exposre_us: 400
