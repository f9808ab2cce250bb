# OCCT's linkrods.step (data/cad/PROVENANCE.md): 37 faces, 18 of them rational B-spline
# blends of order 7 x 11 and 7 x 9 (degree 6 x 10): above the paper's k <= 5. Knot
# insertion cannot lower a degree, so this run uses a chip with larger registers
# (arch_set below: order and net up to 11); with the baseline registers the run stops
# with an error naming the first such face. Model units (millimetres as OCCT reads them).
arch: baseline
arch_set: {max_net: 11, max_order: 11}
camera: {position: [9.5, -2.5, 6.5], look_at: [5.6, 3.25, 1.0], up: [0, 0, 1], fov_degrees: 32,
         width: 160, height: 120}
render: {max_depth: 1, background: [0.12, 0.14, 0.2], ambient: 0.1, model: lt}
lights:
  - point: {position: [12, -8, 14], color: [1, 0.97, 0.92], intensity: 0.75}
  - directional: {direction: [0.5, 0.6, -0.3], color: [0.45, 0.5, 0.6], intensity: 0.3}
materials:
  bronze: {type: phong, color: [0.7, 0.5, 0.3], ks: 0.45, shininess: 50}
shapes:
  - step: {file: ../data/cad/linkrods.step, material: bronze}
