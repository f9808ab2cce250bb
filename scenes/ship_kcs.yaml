# The KCS container-ship hull (data/cad/ship_kcs.igs, PROVENANCE.md): 18 bounded B-spline
# surfaces (IGES 143), 15 bicubic free-form patches of up to 101 x 111 = 11 211 control
# points and 3 planes, read as a B-rep through OpenCASCADE. The host splits every patch
# larger than the chip's 5 x 5 registers by knot insertion (stats.txt [scene]). The hull is
# the starboard half (y >= 0), seen from below the waterline. Model units (mm as read).
arch: baseline
camera: {position: [1200, 3600, -1400], look_at: [3700, 250, 200], up: [0, 0, 1], fov_degrees: 36,
         width: 320, height: 160}
render: {max_depth: 1, background: [0.12, 0.14, 0.2], ambient: 0.1, model: lt}
lights:
  - point: {position: [3000, 9000, 3000], color: [1, 0.97, 0.92], intensity: 0.75}
  - directional: {direction: [-0.3, -0.6, 0.5], color: [0.45, 0.5, 0.6], intensity: 0.3}
materials:
  hull: {type: phong, color: [0.55, 0.18, 0.14], ks: 0.3, shininess: 30}
shapes:
  - iges: {file: ../data/cad/ship_kcs.igs, material: hull}
