%YAML:1.0
---
frames: [ "white", "black", "cols:plain" ]
codes: binary
axes: "cols"
proj_width: 800
proj_height: 600
step: 4
bits_cols: 8
bits_rows: 0
centred: 1
