# Exact quadrics and a torus as rational B-spline patches (9-point quadratic circles).
shapes:
  - sphere: {center: [0, 0, 1], radius: 1}
  - cylinder: {base: [3, 0, 0], axis: [0, 0, 1], radius: 0.5, height: 2}
  - torus:
      center: [-3, 0, 0.5]
      axis: [0, 0, 1]
      major_radius: 1
      minor_radius: 0.25
  - cone:
      base: [0, 0, 0]
      axis: [0, 0, 1]
      radius: 0.5
      height: 1
      # scale, then rotate, then translate
      transform: {scale: 0.8, rotate: {axis: [1, 0, 0], degrees: 30}, translate: [0, 3, 0]}
