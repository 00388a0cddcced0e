# Bad unit file: an LED letter that is not r, g, b or w.
# expect: 6 | key 'plan.display_leds' | 1 to 24 letters r, g, b or w
name: bad
plan:
  kind: hidden
  display_leds: rgx
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
