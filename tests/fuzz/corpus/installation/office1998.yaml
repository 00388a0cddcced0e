# The seed's office (Raskar et al., "The Office of the Future", SIGGRAPH 1998): a 10 x 10 x 10 ft
# room with a desk against the north wall, a white board leaning on the wall on the desk (the
# paper's Figure 7), a poster on the west wall, and a person walking about. The unit hangs near the
# ceiling: five 800x600 projectors, four thrown at the walls and one down on the desk and floor,
# and two 640x480 cameras. Device names match hw/units/office1998.yaml.
# World frame: millimetres, origin at the south-west floor corner, x east, y north, z up.
# Keys: docs/simulated_office.md.
name: office1998
description: the 1998 office of the future, simulated
unit: office1998
seed: 1998
ambient: 0.004          # the room's own light (irradiance; a projector gives ~0.1 on a wall)
motion_step_us: 16667   # the person moves once a frame

frame_clock:
  rate_hz: 60
  slots_per_frame: 24
  rate_error_ppm: 35    # the projectors' oscillator runs a little fast
  phase_us: 4321        # frame 0 starts 4.3 ms after time 0
  jitter_us: 3          # GPIO timestamp jitter of the frame-start edges

room:
  size_mm: [3048, 3048, 3048]
  floor_albedo: 0.3
  ceiling_albedo: 0.8
  wall_albedo: 0.7

objects:
  - name: desk
    position_mm: [1524, 2673, 0]
    parts:
      - {name: top, box: {min_mm: [-800, -375, 720], max_mm: [800, 375, 750]}, albedo: 0.45}
      - {name: leg_sw, box: {min_mm: [-780, -355, 0], max_mm: [-730, -305, 720]}, albedo: 0.2}
      - {name: leg_se, box: {min_mm: [730, -355, 0], max_mm: [780, -305, 720]}, albedo: 0.2}
      - {name: leg_nw, box: {min_mm: [-780, 305, 0], max_mm: [-730, 355, 720]}, albedo: 0.2}
      - {name: leg_ne, box: {min_mm: [730, 305, 0], max_mm: [780, 355, 720]}, albedo: 0.2}

  # A 900 x 600 mm white board standing on the desk, its top leaning on the north wall (15 deg).
  - name: board
    movable: true
    position_mm: [1524, 2888, 750]
    rotation_deg: [-15, 0, 0]
    parts:
      - name: face
        box: {min_mm: [-450, -12, 0], max_mm: [450, 0, 600]}
        albedo: 0.85
        specular: 0.15    # a whiteboard's sheen
        shininess: 30

  - name: poster
    parts:
      - name: print
        quad: {corner_mm: [2, 1200, 1900], u_mm: [0, 600, 0], v_mm: [0, 0, -850]}
        albedo: 0.9
        texture: poster.png

  # A person: legs, torso and head, walking a loop in the middle of the room.
  - name: person
    path:
      loop: true
      waypoints:
        - {t_s: 0, position_mm: [900, 900, 0], heading_deg: 0}
        - {t_s: 4, position_mm: [2100, 900, 0], heading_deg: 0}
        - {t_s: 6, position_mm: [2100, 1700, 0], heading_deg: 90}
        - {t_s: 10, position_mm: [900, 1700, 0], heading_deg: 180}
        - {t_s: 12, position_mm: [900, 900, 0], heading_deg: 270}
    parts:
      - {name: legs, cylinder: {base_mm: [0, 0, 0], radius_mm: 170, height_mm: 900}, albedo: 0.25}
      - {name: torso, box: {min_mm: [-200, -120, 900], max_mm: [200, 120, 1450]}, albedo: 0.5}
      - {name: head, sphere: {centre_mm: [0, 0, 1580], radius_mm: 110}, albedo: 0.6}

# The tracked viewer walking along the south side, eyes at 1.65 m.
viewer:
  path:
    loop: true
    waypoints:
      - {t_s: 0, position_mm: [800, 500, 1650]}
      - {t_s: 5, position_mm: [2250, 500, 1650]}
      - {t_s: 10, position_mm: [800, 500, 1650]}

projectors:
  - {name: wall_north, size_px: [800, 600], focal_px: [900, 900], distortion: [0.01, 0, 0, 0, 0],
     position_mm: [1524, 700, 2850], look_at_mm: [1524, 3048, 1300], brightness: 1.0, contrast: 800}
  - {name: wall_east, size_px: [800, 600], focal_px: [900, 900], distortion: [0.01, 0, 0, 0, 0],
     position_mm: [700, 1524, 2850], look_at_mm: [3048, 1524, 1300], brightness: 1.0, contrast: 800}
  - {name: wall_south, size_px: [800, 600], focal_px: [900, 900], distortion: [0.01, 0, 0, 0, 0],
     position_mm: [1524, 2348, 2850], look_at_mm: [1524, 0, 1300], brightness: 1.0, contrast: 800}
  - {name: wall_west, size_px: [800, 600], focal_px: [900, 900], distortion: [0.01, 0, 0, 0, 0],
     position_mm: [2348, 1524, 2850], look_at_mm: [0, 1524, 1300], brightness: 1.0, contrast: 800}
  - {name: desk, size_px: [800, 600], focal_px: [700, 700], distortion: [0.01, 0, 0, 0, 0],
     position_mm: [1524, 1900, 2900], look_at_mm: [1524, 2600, 750], brightness: 1.0, contrast: 800}

cameras:
  - name: cam_left
    size_px: [640, 480]
    focal_px: [480, 480]
    principal_px: [321.5, 238.0]
    distortion: [-0.08, 0.02, 0.0005, -0.0003, 0]
    position_mm: [500, 400, 2800]
    look_at_mm: [1524, 2700, 900]
    sensor: {sensitivity_e_per_us: 120, full_well_e: 10000, read_noise_e: 8, gain: 1.0,
             gamma: 1.0, bits: 8, defocus_px: 0.5}
  - name: cam_right
    size_px: [640, 480]
    focal_px: [485, 484]
    principal_px: [318.0, 241.5]
    distortion: [-0.075, 0.018, -0.0004, 0.0002, 0]
    position_mm: [2548, 400, 2800]
    look_at_mm: [1524, 2700, 900]
    sensor: {sensitivity_e_per_us: 120, full_well_e: 10000, read_noise_e: 8, gain: 1.0,
             gamma: 1.0, bits: 8, defocus_px: 0.5}
