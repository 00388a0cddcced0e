# An LC4500-style unit: one DLP LightCrafter 4500 (DLPC350) fed 24 bit-planes a frame over HDMI at
# 60 Hz, one monochrome camera on V4L2 triggered by a host GPIO line in the pattern slots.
# Keys: docs/unit_description.md.
name: lc4500
description: DLP LightCrafter 4500 with one GPIO-triggered 1280x1024 mono camera

timing:
  frame_rate_hz: 60
  slots_per_frame: 24
  settle_us: 20            # DMD mirror settle after each plane change
  max_pair_gap_slots: 1
  budget_headroom: 0.2
  max_realtime_task_us: 50
  worker_threads: 1

plan:
  kind: hidden             # 1998 scheme: one pattern/complement pair a frame, the rest display
  code_patterns: 10        # 1024 columns resolved: a code set in 12 frames (5 a second)
  references: true
  display_leds: g
  pair_slot: 0

projectors:
  - name: lc4500
    width: 912
    height: 1140
    controller: dlpc350
    usb: "0451:6401"
    frame_start_line: gpiochip0:17   # TRIG_OUT_2 (start of each 24-plane buffer)
    scanout_connector: HDMI-A-1

cameras:
  - name: cam0
    width: 1280
    height: 1024
    backend: v4l2
    device: /dev/video0
    trigger_line: gpiochip0:22
    pixel_format: GREY
    gain: 2.0
    max_fps: 150
    readout_us: 5000
    exposure_us: 500
    min_exposure_us: 20
    max_exposure_us: 1000000
    trigger_latency_min_us: 5
    trigger_latency_max_us: 40

viewer:
  tracked: false
  position_m: [0.0, -2.0, 1.6]

frame_lock:
  max_rate_error_ppm: 500
  locked_phase_error_us: 20
  lock_after: 8
  reject_beyond_us: 1000
  relock_after: 4
  holdover_after_frames: 3

realtime:
  lock_memory: true
  fifo: true
  fifo_priority: 80
  cpu: 1
  dma_latency: true
  prefault_stack_kib: 256

tasks:
  - {name: capture,     period_frames: 1,  budget_us: 1000, priority: 10, thread: worker}
  - {name: decode,      period_frames: 1,  budget_us: 2500, priority: 20, thread: worker}
  - {name: triangulate, period_frames: 1,  budget_us: 2500, priority: 30, thread: worker}
  - {name: model,       period_frames: 4,  budget_us: 8000, priority: 40, thread: worker}
  - {name: render,      period_frames: 1,  budget_us: 4000, priority: 5,  thread: worker, essential: true}
  - {name: present,     period_frames: 1,  budget_us: 30,   priority: 0,  thread: realtime, essential: true}
  - {name: diagnostics, period_frames: 30, budget_us: 3000, priority: 90, thread: worker}
