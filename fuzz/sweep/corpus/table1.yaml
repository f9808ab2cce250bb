# Study 1 (docs/dse.md): Table 1 on frames. The paper picks the bisecting unit by
# multipliers x steps per control point (Table 1: serial algorithm, one parallel CU);
# here each choice renders whole 64x48 frames of scenes of order 2 (bilinear), 3 (sphere,
# torus), 4 (teapot) and 5 (a degree-elevated patch): cycles per frame against area.
# skip.bezier is off so every patch goes through the Oslo datapath the table is about
# (the teapot's Bezier patches would otherwise take the de Casteljau adds).
#   rbsim sweep configs/sweeps/table1.yaml          (48 points; out/sweeps/table1/)
run:
  arch: baseline
  scene: scenes/order4.yaml          # replaced by the scene axis
  camera: {width: 64, height: 48}    # the scene files aim the camera
  render: {max_depth: 1, background: [0.12, 0.14, 0.2], model: lt}
  lights:
    - point: {position: [-6, -10, 12], color: [1, 0.97, 0.9], intensity: 1}
  intersect: {max_depth: 10}
  skip: {bezier: false}
grid:
  scene: [scenes/order2.yaml, scenes/order3.yaml, scenes/order4.yaml, scenes/order5.yaml]
  arch.subdivision.bisecting_unit.algorithm: [serial, parallel]
  arch.subdivision.bisecting_unit.unit: [serial, parallel]
  arch.subdivision.bisecting_unit.pipelined: [true, false]
# The classic (divider) CU computes the classic Oslo algorithm only (Table 2), so its
# points name the Oslo variant too.
points:
  - {scene: scenes/order2.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order2.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order2.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order2.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order3.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order3.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order3.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order3.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order4.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order4.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order4.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order4.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order5.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order5.yaml, arch.subdivision.bisecting_unit.algorithm: serial, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
  - {scene: scenes/order5.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: true, intersect.oslo: classic}
  - {scene: scenes/order5.yaml, arch.subdivision.bisecting_unit.algorithm: parallel, arch.subdivision.bisecting_unit.unit: classic, arch.subdivision.bisecting_unit.pipelined: false, intersect.oslo: classic}
