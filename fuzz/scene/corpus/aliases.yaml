row: &r [[0, 0, 0, 1], [0, 1, 0, 1]]
shapes:
  - patch: {order: [2, 2], knots_u: [0, 0, 1, 1], knots_v: [0, 0, 1, 1], points: [*r, [[1, 0, 0, 1], [1, 1, 0, 1]]]}
