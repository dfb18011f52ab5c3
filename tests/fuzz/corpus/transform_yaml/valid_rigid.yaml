schema_version: 1
robot_from_camera:
  description: "p_in_robot = robot_from_camera * p_in_camera"
  matrix: [[0, -1, 0, 0.5], [1, 0, 0, 0.25], [0, 0, 1, -0.125], [0, 0, 0, 1]]
  quaternion: [0, 0, 0.7071067811865476, 0.7071067811865476]
  translation: [0.5, 0.25, -0.125]
