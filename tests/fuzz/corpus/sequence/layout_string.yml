%YAML:1.0
---
layout: "refs-pairs"
proj_width: 1920
proj_height: 1080
