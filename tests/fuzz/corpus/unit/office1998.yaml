# The 1998 office unit (Raskar et al., "The Office of the Future"): five 800x600 equal-bit-time
# DLP projectors at 60 Hz (four on the walls, one down on the desk and floor) and two 640x480
# cameras at 60 frames/s near the ceiling, one tracked viewer. Binary codes hidden in one
# pattern/complement pair a frame, projectors taking turns; each camera captures every frame.
# Keys: docs/unit_description.md.
name: office1998
description: five 800x600 projectors, two 640x480 cameras, tracked viewer (SIGGRAPH 1998)

timing:
  frame_rate_hz: 60
  slots_per_frame: 24
  settle_us: 20
  max_pair_gap_slots: 1
  budget_headroom: 0.2
  max_realtime_task_us: 50
  worker_threads: 1

plan:
  kind: hidden
  code_patterns: 20        # 10 column bits (800 columns) then 10 row bits (600 rows)
  references: true         # white and black frames: per-pixel threshold and reflectance
  display_leds: w
  pair_slot: 0

projectors:
  - {name: wall_north, width: 800, height: 600, controller: generic, frame_start_line: gpiochip0:17, scanout_connector: DP-1}
  - {name: wall_east,  width: 800, height: 600, controller: generic, scanout_connector: DP-2}
  - {name: wall_south, width: 800, height: 600, controller: generic, scanout_connector: DP-3}
  - {name: wall_west,  width: 800, height: 600, controller: generic, scanout_connector: DP-4}
  - {name: desk,       width: 800, height: 600, controller: generic, scanout_connector: DP-5}

cameras:
  - name: cam_left
    width: 640
    height: 480
    backend: v4l2
    device: /dev/video0
    trigger_line: gpiochip0:22
    pixel_format: GREY
    max_fps: 60
    readout_us: 8000
    exposure_us: 500       # under 700 us: inside one 694 us slot
    trigger_latency_min_us: 5
    trigger_latency_max_us: 50
  - name: cam_right
    width: 640
    height: 480
    backend: v4l2
    device: /dev/video1
    trigger_line: gpiochip0:23
    pixel_format: GREY
    max_fps: 60
    readout_us: 8000
    exposure_us: 500
    trigger_latency_min_us: 5
    trigger_latency_max_us: 50

viewer:
  tracked: true
  position_m: [1.5, 1.5, 1.2]   # seated, mid-office (10 ft = 3.05 m a side)

realtime:
  fifo: true
  cpu: 1

simulation:
  installation: ../installations/office1998.yaml   # its simulated office (relative to this file)
