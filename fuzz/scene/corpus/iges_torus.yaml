# The OCCT torus: one non-rational Bezier surface of degree 12 x 12 (13 x 13 net, order 13,
# beyond the paper's k <= 5 chip but inside the golden model's limit of 16), closed in u
# and v. Its trimming curves (entities 102, 126, 142, 144) are skipped with a warning.
# Order-13 subdivision is costly: about 230 rays/s on one core (1600 rays from +z, 7.0 s).
shapes:
  - iges: {file: ../data/nurbs/iges/OCC26138_Torus.igs}
