image_width: 1280
image_height: 720
camera_name: "fisheye: left"
camera_matrix: {rows: 3, cols: 3, data: [400.5, 0, 640.25, 0, 401, 360, 0, 0, 1]}
distortion_model: equidistant
distortion_coefficients: {rows: 4, cols: 1, data: [0.1, -0.02, 0.003, -0.0004]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [400.5, 0, 640.25, 0, 0, 401, 360, 0, 0, 0, 1, 0]}
