# The Newell teapot (32 bicubic Bezier patches, z up, spout along +x), as in the paper's
# test scenes. `rbsim rays --scene scenes/teapot.yaml --rays R.csv --out O.csv`.
intersect:
  max_depth: 12
  hit: nearest
  leaf: newton
shapes:
  - teapot: {}
