# Table 1 on frames, order 4: the Newell teapot (32 bicubic Bezier patches).
camera: {position: [2.5, -9, 5], look_at: [0.2, 0, 1.2], fov_degrees: 38}
shapes:
  - teapot: {}
