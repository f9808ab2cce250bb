# Explicit rational patches. points[i][j] = [x, y, z, w]: Cartesian point with index i
# along u, j along v, and its weight.
shapes:
  # Quarter cylinder of radius 1 about the z axis, 0 <= z <= 1: a quadratic rational arc
  # (middle weight sqrt(2)/2 makes it an exact circle) swept linearly along z.
  - patch:
      order: [3, 2]
      knots_u: [0, 0, 0, 1, 1, 1]
      knots_v: [0, 0, 1, 1]
      points:
        - [[1, 0, 0, 1], [1, 0, 1, 1]]
        - [[1, 1, 0, 0.70710678118654752], [1, 1, 1, 0.70710678118654752]]
        - [[0, 1, 0, 1], [0, 1, 1, 1]]
  # A bicubic B-spline (two spans along u) lifted in the middle, with uneven weights.
  - patch:
      order: [4, 4]
      knots_u: [0, 0, 0, 0, 0.5, 1, 1, 1, 1]
      knots_v: [0, 0, 0, 0, 1, 1, 1, 1]
      points:
        - [[0, 0, 0, 1], [0, 1, 0, 1], [0, 2, 0, 1], [0, 3, 0, 1]]
        - [[1, 0, 0, 1], [1, 1, 1, 2], [1, 2, 1, 2], [1, 3, 0, 1]]
        - [[2, 0, 0, 1], [2, 1, 1, 0.5], [2, 2, 1, 0.5], [2, 3, 0, 1]]
        - [[3, 0, 0, 1], [3, 1, 1, 1], [3, 2, 1, 1], [3, 3, 0, 1]]
        - [[4, 0, 0, 1], [4, 1, 0, 1], [4, 2, 0, 1], [4, 3, 0, 1]]
      transform: {translate: [2, -1.5, 0]}
