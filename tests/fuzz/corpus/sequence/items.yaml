%YAML:1.0
---
frames: [ "white", "black", "col9", "col9~", "col8", "col8~", "col7", "col6", "col5", "col4", "col3", "col2", "col1", "col0", "rows:pairs" ]
proj_width: 640
proj_height: 480
step: 1
