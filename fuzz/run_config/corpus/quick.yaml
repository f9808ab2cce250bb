# The default scene at 64x48 with one mirror bounce and shallower subdivision: a smoke run
# of a few hundred milliseconds (rbsim run configs/run/quick.yaml).
include: [default.yaml]
camera: {width: 64, height: 48}
render: {max_depth: 1}
intersect: {max_depth: 8}
