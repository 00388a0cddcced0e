# The simulated default that the README's demo runs: the 1998 office unit (office1998.yaml) with
# every device simulated: cameras on the sim backend, no GPIO lines, no KMS connectors, and the
# real-time thread left unprivileged. Keep it in step with office1998.yaml.
# Keys: docs/unit_description.md.
name: default
description: simulated office1998 unit, five 800x600 projectors, two 640x480 cameras, tracked viewer (SIGGRAPH 1998)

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
  - {name: wall_north, width: 800, height: 600, controller: generic}
  - {name: wall_east,  width: 800, height: 600, controller: generic}
  - {name: wall_south, width: 800, height: 600, controller: generic}
  - {name: wall_west,  width: 800, height: 600, controller: generic}
  - {name: desk,       width: 800, height: 600, controller: generic}

cameras:
  - name: cam_left
    width: 640
    height: 480
    backend: sim
    device: sim_cam0
    pixel_format: GREY
    max_fps: 60
    readout_us: 8000
    exposure_us: 500       # under 700 us: inside one 694 us slot
    trigger_latency_min_us: 5
    trigger_latency_max_us: 50
  - name: cam_right
    width: 640
    height: 480
    backend: sim
    device: sim_cam1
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
  fifo: false

simulation:
  installation: ../installations/office1998.yaml

# What a charged simulated clock's figures stand for (procamd --simulate --clock charged): the
# machine the simulation runs on, as it is.
target:
  name: the machine running the simulation
  cpu_scale: 1.0
  gpu_scale: 1.0
  source: no target measured yet; the figures are this machine's own   # the office it runs in (relative to this file)
