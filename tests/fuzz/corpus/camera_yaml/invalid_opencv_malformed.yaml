%YAML:1.0
---
image_width: 1
camera_matrix: [1, 2
