# The golden model on the teapot alone, lit by a directional light and a point light;
# shows a run config that names a scene file instead of inline shapes.
arch: baseline
scene: ../../scenes/teapot.yaml
camera:
  position: [6, -9, 6]
  look_at: [0.2, 0, 1.4]
  up: [0, 0, 1]
  fov_degrees: 32
  width: 160
  height: 120
render: {model: golden, max_depth: 0, background: [0.05, 0.05, 0.08], ambient: 0.1}
lights:
  - directional: {direction: [-1, 1, -2], color: [1, 0.95, 0.85], intensity: 0.8}
  - point: {position: [-10, -6, 8], color: [0.4, 0.5, 0.7], intensity: 0.5}
materials:
  default: {type: phong, color: [0.7, 0.72, 0.78], ks: 0.4, shininess: 50}
