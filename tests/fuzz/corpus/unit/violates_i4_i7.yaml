# Loads (every value is in its range) but its hidden plan breaks I4 in every frame and I7 twice:
# the trigger fires 15 us into the slot (settle 20 - least latency 5), so 15 + 200 us worst
# latency + 500 us exposure = 715 us overruns the 694.444 us slot; the worker budgets add up to
# 18 ms of a 16.7 ms frame; the real-time task's 200 us budget is over the 50 us allowed.
name: violates_i4_i7
timing: {settle_us: 20}
plan: {kind: hidden, code_patterns: 4}
projectors:
  - {name: p0, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: c0, width: 640, height: 480, backend: sim, max_fps: 60, readout_us: 8000,
     exposure_us: 500, trigger_latency_min_us: 5, trigger_latency_max_us: 200}
tasks:
  - {name: render, budget_us: 9000, essential: true}
  - {name: decode, budget_us: 9000}
  - {name: present, budget_us: 200, thread: realtime, essential: true}
