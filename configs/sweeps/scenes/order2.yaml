# Table 1 on frames, order 2: two bilinear (order 2 x 2) saddles.
camera: {position: [0, -6, 4], look_at: [0, 0, 0.3], fov_degrees: 45}
shapes:
  - bilinear: {p00: [-2, -1, 0], p10: [0, -1, 1.2], p01: [-2, 1, 1.2], p11: [0, 1, 0]}
  - bilinear: {p00: [0.2, -1, 1], p10: [2.2, -1, 0], p01: [0.2, 1, 0], p11: [2.2, 1, 1]}
