include: []
arch: baseline
arch_set: {clock_mhz: 10}
shapes:
  - sphere: {center: [0, 0, 0], radius: 1, material: red}
lights:
  - point: {position: [0, 5, 5], color: [1, 1, 1], intensity: 2}
  - directional: {direction: [0, -1, 0]}
materials:
  red: {type: phong, color: [1, 0, 0], ks: 0.5, shininess: 20, reflectance: 0.1}
  blue: {type: lambert, color: [0, 0, 1]}
camera: {width: 32, height: 24, position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0]}
render: {tile_size: 16}
