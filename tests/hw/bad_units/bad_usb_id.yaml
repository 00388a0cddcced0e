# Bad unit file: a USB id that is not VVVV:PPPP.
# expect: 11 | key 'projectors[0].usb' | a USB id VVVV:PPPP in hex
name: bad
plan:
  kind: hidden
projectors:
  - name: lc4500
    width: 912
    height: 1140
    controller: dlpc350
    usb: "451:6401"
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
