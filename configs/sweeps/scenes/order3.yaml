# Table 1 on frames, order 3: an exact sphere and torus (rational quadratic patches).
camera: {position: [-1, -7, 3], look_at: [-1, 0, 0.6], fov_degrees: 40}
shapes:
  - sphere: {center: [0.6, 0, 1], radius: 1}
  - torus: {center: [-2.2, 0, 0.4], axis: [0, 0, 1], major_radius: 1, minor_radius: 0.35}
