image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [536.0734, 0, .nan, 0, 536.0163, 235.5368, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.265, -0.0467, 0.0018, -0.00031, 0.2524]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [536.0734, 0, 342.3703, 0, 0, 536.0163, 235.5368, 0, 0, 0, 1, 0]
