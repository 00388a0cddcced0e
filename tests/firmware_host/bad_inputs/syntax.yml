%YAML:1.0
---
camera:
  camera_matrix: [1, 2
  rms: 0.2
