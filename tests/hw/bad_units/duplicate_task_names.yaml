# Bad unit file: two tasks of one name.
# expect: 13 | key 'tasks[2].name' | a name no other item of 'tasks' has ('decode' is already tasks[0])
name: bad
plan:
  kind: hidden
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}
tasks:
  - {name: decode, budget_us: 2000}
  - {name: render, budget_us: 4000, essential: true}
  - {name: decode, budget_us: 1000}
