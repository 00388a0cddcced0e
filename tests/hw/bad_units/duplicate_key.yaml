# Bad unit file: one key twice in a map.
# expect: 10 | key 'projectors[0].width' | each key once in a map
name: bad
plan:
  kind: hidden
projectors:
  - name: lc4500
    width: 912
    height: 1140
    width: 1824
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
