# NIST CTC-02 (data/cad/PROVENANCE.md): the largest NIST test part here, 487 trimmed faces
# (planes, cylinders, cones, spheres and 28 rational B-spline blends, 117 holes), read from
# STEP through OpenCASCADE (its PMI annotations are not geometry and are skipped). OCCT's
# STEP translation of this 3.4 MB file takes most of the load time (~1 min on one core).
# Millimetres. 160 x 120 keeps an lt frame short.
arch: baseline
camera: {position: [1100, -900, 900], look_at: [0, 390, -160], up: [0, 0, 1], fov_degrees: 34,
         width: 160, height: 120}
render: {max_depth: 1, background: [0.12, 0.14, 0.2], ambient: 0.1, model: lt}
lights:
  - point: {position: [1500, -1500, 2000], color: [1, 0.97, 0.92], intensity: 0.75}
  - directional: {direction: [0.5, 0.6, -0.3], color: [0.45, 0.5, 0.6], intensity: 0.3}
materials:
  steel: {type: phong, color: [0.55, 0.57, 0.6], ks: 0.4, shininess: 40}
shapes:
  - step: {file: ../data/cad/nist_ctc_02_asme1_ap203.stp, material: steel}
