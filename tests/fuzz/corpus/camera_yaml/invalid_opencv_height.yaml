%YAML:1.0
---
camera_name: narrow_stereo
image_width: 640
image_height: -1
distortion_model: plumb_bob
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3607340000000005e+02, 0., 3.4237029999999999e+02, 0.,
       5.3601629999999995e+02, 2.3553680000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -2.6500000000000001e-01, -4.6699999999999998e-02,
       1.8000000000000000e-03, -3.1000000000000000e-04,
       2.5240000000000001e-01 ]
avg_reprojection_error: 1.8750000000000000e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1.2500000000000000e-01, 2.5000000000000000e-01,
       3.3333333333333331e-01 ]
