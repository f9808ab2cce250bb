# The default run, compiled into rbsim: `rbsim run` with no config renders this file.
# The Newell teapot with an exact NURBS sphere and torus (rational B-spline surfaces of
# revolution, Piegl-Tiller) over a bilinear ground patch; one point light; 320x240.
arch: baseline
camera:
  position: [2.5, -15, 7.5]
  look_at: [0.3, 0.6, 1.3]
  up: [0, 0, 1]
  fov_degrees: 34
  width: 320
  height: 240
render: {max_depth: 2, background: [0.12, 0.14, 0.2], ambient: 0.12, model: lt}
lights:
  - point: {position: [-9, -12, 16], color: [1, 0.97, 0.9], intensity: 1}
materials:
  porcelain: {type: phong, color: [0.8, 0.28, 0.18], ks: 0.45, shininess: 40}
  mirror: {type: phong, color: [0.04, 0.04, 0.05], ks: 0.7, shininess: 200, reflectance: 0.85}
  gold: {type: phong, color: [0.75, 0.55, 0.18], ks: 0.55, shininess: 60, reflectance: 0.15}
  ground: {type: lambert, color: [0.5, 0.52, 0.48], reflectance: 0.15}
shapes:
  - teapot: {material: porcelain}
  - sphere: {center: [5.2, 1.8, 1.4], radius: 1.4, material: mirror}
  - torus: {center: [-5.4, 1.6, 0.5], axis: [0, 0, 1], major_radius: 1.3, minor_radius: 0.5,
            material: gold}
  - bilinear: {p00: [-14, -9, 0], p10: [14, -9, 0], p01: [-14, 13, 0], p11: [14, 13, 0],
               material: ground}
