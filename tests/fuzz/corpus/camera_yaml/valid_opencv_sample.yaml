%YAML:1.0
---
nframes: 3
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3e+02, 0., 3.4e+02, 0., 5.3e+02, 2.3e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 4
   cols: 1
   dt: f
   data: [ -2.8e-01, 2.5e-02, 1.2e-03, -1.3e-04 ]
avg_reprojection_error: 0.4
