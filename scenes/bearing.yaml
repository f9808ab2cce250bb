# OCCT's bearing.iges (data/cad/PROVENANCE.md): 213 trimmed B-spline faces (IGES 144 on
# 128, degrees 1 to 6, all polynomial), read as a B-rep through OpenCASCADE. Nine faces
# have order 7 or more (degree 6 x 3, 8 x 3), above the paper's k <= 5, so this run uses a
# chip with registers for order 9 (arch_set below). Units as OCCT reads the file.
arch: baseline
arch_set: {max_net: 9, max_order: 9}
camera: {position: [0.13, -0.16, 0.13], look_at: [0.002, -0.0075, 0.0157], up: [0, 0, 1],
         fov_degrees: 36, width: 160, height: 120}
render: {max_depth: 1, background: [0.12, 0.14, 0.2], ambient: 0.1, model: lt}
lights:
  - point: {position: [0.2, -0.3, 0.4], color: [1, 0.97, 0.92], intensity: 0.75}
  - directional: {direction: [0.5, 0.6, -0.3], color: [0.45, 0.5, 0.6], intensity: 0.3}
materials:
  steel: {type: phong, color: [0.55, 0.57, 0.6], ks: 0.5, shininess: 60}
shapes:
  - iges: {file: ../data/cad/bearing.iges, material: steel}
