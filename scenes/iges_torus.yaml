# The OCCT torus: one non-rational Bezier surface of degree 12 x 12 (13 x 13 net, order 13,
# beyond the paper's k <= 5 chip but inside the golden model's limit of 16), closed in u
# and v. Read through OpenCASCADE (its entity 144 makes it a trimmed surface) or, without
# it, by the entity-128 reader (trims skipped with a warning). Order 13 is above the
# baseline registers (arch.max_order 5): run it with --set arch.max_order=13
# --set arch.max_net=13 (a chip with larger registers).
# Order-13 subdivision is costly: about 230 rays/s on one core (1600 rays from +z, 7.0 s).
shapes:
  - iges: {file: ../data/nurbs/iges/OCC26138_Torus.igs}
