# Bad unit file: yes is not a boolean here.
# expect: 11 | key 'viewer.tracked' | true or false
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
viewer:
  tracked: yes
