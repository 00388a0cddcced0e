%YAML:1.0
---
# After '...', a second document that starts with '-' but not '---': OpenCV's parser loops on
# it forever.
camera_matrix: 1
...
- again
