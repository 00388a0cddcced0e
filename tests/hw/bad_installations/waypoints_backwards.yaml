# Bad installation: waypoint times must increase.
name: bad
room: {size_mm: [3000, 3000, 3000]}
objects:
  - name: thing
    path:
      waypoints:
        - {t_s: 2, position_mm: [0, 0, 0]}
        - {t_s: 1, position_mm: [1, 0, 0]}
    parts:
      - {name: b, box: {min_mm: [0, 0, 0], max_mm: [1, 1, 1]}}
projectors:
  - {name: p, size_px: [800, 600], focal_px: [900, 900], position_mm: [1500, 500, 2800], look_at_mm: [1500, 3000, 1300]}
cameras:
  - {name: c, size_px: [640, 480], focal_px: [480, 480], position_mm: [500, 400, 2800], look_at_mm: [1500, 2700, 900]}
# expect: 9 | key 'objects[0].path.waypoints[1].t_s' | a time after the previous waypoint's (2 s)
