schema_version: 1
map_from_odom:
  description: "similarity"
  quaternion: [0, 0, 0, 1]
  translation: [1, 2, 3]
  scale: 2
  scale_variance: 1.0e-06
  covariance: [[1.0e-06, 0, 0, 0, 0, 0], [0, 1.0e-06, 0, 0, 0, 0], [0, 0, 1.0e-06, 0, 0, 0], [0, 0, 0, 1.0e-06, 0, 0], [0, 0, 0, 0, 1.0e-06, 0], [0, 0, 0, 0, 0, 1.0e-06]]
  sigma_rotation_deg: [0.057295779513082325, 0.057295779513082325, 0.057295779513082325]
  sigma_translation_mm: [1, 1, 1]
