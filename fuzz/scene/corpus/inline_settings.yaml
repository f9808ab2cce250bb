intersect: {max_depth: 10, hit: any}
shapes:
  - sphere: {center: [0, 0, 0], radius: 1, transform: {scale: [1, 2, 1], rotate: {axis: [0, 0, 1], degrees: 30}, translate: [1, 0, 0]}}
  - torus: {center: [0, 0, 0], axis: [0, 0, 1], major_radius: 2, minor_radius: 0.5}
  - cone: {base: [0, 0, 0], axis: [0, 1, 0], radius: 1, height: 2}
  - cylinder: {base: [0, 0, 0], axis: [1, 0, 0], radius: 1, height: 2}
  - bilinear: {p00: [0, 0, 0], p10: [1, 0, 0], p01: [0, 1, 0], p11: [1, 1, 1]}
  - teacup: {}
  - teaspoon: {}
