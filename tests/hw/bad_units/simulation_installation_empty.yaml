# Bad unit file: a simulated office named by an empty path.
# expect: 10 | key 'simulation.installation' | a path to an installation file (YAML), relative to the unit file's folder
name: bad
projectors:
  - {name: lc4500, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: cam0, width: 1280, height: 1024, backend: sim, max_fps: 150, exposure_us: 500}

simulation:
  installation: ""
