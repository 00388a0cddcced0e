%YAML:1.0
---
focal: 1000
