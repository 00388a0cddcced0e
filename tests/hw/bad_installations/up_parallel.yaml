# Bad installation: up along the line of sight.
name: bad
room: {size_mm: [3000, 3000, 3000]}
projectors:
  - {name: p, size_px: [800, 600], focal_px: [900, 900], position_mm: [1500, 500, 2800], look_at_mm: [1500, 500, 100]}
cameras:
  - {name: c, size_px: [640, 480], focal_px: [480, 480], position_mm: [500, 400, 2800], look_at_mm: [1500, 2700, 900]}
# expect: 5 | key 'projectors[0].look_at_mm' | give 'up'
