# Bad unit file: three mistakes in one file: all reported.
# expect: 7 | key 'timing.frame_rate_hz' | a number 1 to 1000
# expect: 9 | key 'projectors[0].width' | an integer 1 to 16384
# expect: 11 | key 'tasks[0].thread' | one of realtime, worker
name: bad
timing:
  frame_rate_hz: 0
projectors:
  - {name: lc4500, width: -1, height: 1140}
tasks:
  - {name: present, budget_us: 30, thread: rt}
