# The default scene lit from low on one side: long shadows across the ground, so about a
# fifth of the shadow rays are blocked (default frame: 1 in 15). The frame tools/bench-frame
# times skip.any_hit on besides the default one (rbsim run configs/run/low_light.yaml).
include: [default.yaml]
lights:
  - point: {position: [16, 1.6, 2.2], color: [1, 0.97, 0.9], intensity: 1}
