a_from_b:
  matrix: [[1, 0
