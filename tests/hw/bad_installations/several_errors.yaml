# Bad installation: three mistakes reported together.
name: bad
ambient: -1
room: {size_mm: [3000, 3000, 3000]}
objects:
  - name: thing
    parts:
      - {name: b, box: {min_mm: [0, 0, 0], max_mm: [1, 1, 1]}, albedo: 1.5}
projectors:
  - {name: p, size_px: [800, 600], focal_px: [0, 900], position_mm: [1500, 500, 2800], look_at_mm: [1500, 3000, 1300]}
cameras:
  - {name: c, size_px: [640, 480], focal_px: [480, 480], position_mm: [500, 400, 2800], look_at_mm: [1500, 2700, 900]}
# expect: 3 | key 'ambient' | a number 0 to 100
# expect: 8 | key 'objects[0].parts[0].albedo' | a number 0 to 1
# expect: 10 | key 'projectors[0].focal_px[0]' | a number 1 to 1000000
