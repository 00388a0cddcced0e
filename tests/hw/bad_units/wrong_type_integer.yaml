# Bad unit file: a word where a number belongs.
# expect: 8 | key 'projectors[0].width' | an integer 1 to 16384
name: bad
plan:
  kind: hidden
projectors:
  - name: lc4500
    width: wide
    height: 1140
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
