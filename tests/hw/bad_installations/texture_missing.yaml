# Bad installation: a texture file that is not there.
name: bad
room: {size_mm: [3000, 3000, 3000]}
objects:
  - name: thing
    parts:
      - {name: q, quad: {corner_mm: [0, 0, 0], u_mm: [100, 0, 0], v_mm: [0, 100, 0]}, texture: no_such_poster.png}
projectors:
  - {name: p, size_px: [800, 600], focal_px: [900, 900], position_mm: [1500, 500, 2800], look_at_mm: [1500, 3000, 1300]}
cameras:
  - {name: c, size_px: [640, 480], focal_px: [480, 480], position_mm: [500, 400, 2800], look_at_mm: [1500, 2700, 900]}
# expect: 7 | key 'objects[0].parts[0].texture' | a readable PNG file
