%YAML:1.0
---
# Written by procam patterns; `procam decode --layout` reads it.
frames: [ "cols:pairs", "rows:pairs", "white", "black" ]
codes: gray
axes: "cols,rows"
proj_width: 1024
proj_height: 768
step: 1
bits_cols: 10
bits_rows: 10
centred: 0
