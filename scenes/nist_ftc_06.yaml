# NIST FTC-06 (data/cad/PROVENANCE.md): a machined prismatic part, 144 trimmed faces of
# planes, cylinders, cones, spheres and tori (39 holes), read from STEP through
# OpenCASCADE; every face an exact rational B-spline patch with its trim loops, split to
# the chip's 5 x 5 registers. Millimetres. `tools/run run scenes/nist_ftc_06.yaml`.
arch: baseline
camera: {position: [420, -380, 330], look_at: [0, 50, -124], up: [0, 0, 1], fov_degrees: 38,
         width: 320, height: 240}
render: {max_depth: 1, background: [0.12, 0.14, 0.2], ambient: 0.1, model: lt}
lights:
  - point: {position: [600, -900, 800], color: [1, 0.97, 0.92], intensity: 0.75}
  - directional: {direction: [0.5, 0.6, -0.3], color: [0.45, 0.5, 0.6], intensity: 0.3}
materials:
  aluminium: {type: phong, color: [0.62, 0.64, 0.68], ks: 0.35, shininess: 30}
shapes:
  - step: {file: ../data/cad/nist_ftc_06_asme1_rd.stp, material: aluminium}
