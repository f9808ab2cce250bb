# CAD geometry read from files (paths relative to this folder): IGES entity-128 surfaces
# with their entity-124 transforms, and Wavefront OBJ free-form surfaces. The IGES files
# are in their own units (the cone in mm, the lens in inches); transforms bring them to a
# common scale. Trim curves and B-rep topology in the files are ignored (with a warning).
shapes:
  # I-DEAS cone (r = 35, h = 100 along +y) and its base disc, stood up along +z.
  - iges:
      file: ../data/nurbs/iges/OCC8842_cone_Ideas.igs
      transform: {scale: 0.02, rotate: {axis: [1, 0, 0], degrees: 90}}
  # Nine bicubic 16x16 B-spline surfaces of a sunglasses lens (about 2.5 x 1.3 in, near
  # x = -12.8, y = -2 in the file), moved next to the cone.
  - iges:
      file: ../data/nurbs/iges/sunglasses_lens.igs
      transform: {translate: [15.8, 2, 0]}
  # A bicubic Bezier bump and a rational B-spline quarter cylinder.
  - obj:
      file: ../data/nurbs/obj/bezier_bump.obj
      transform: {scale: 0.3, translate: [-3, 0, 0]}
  - obj:
      file: ../data/nurbs/obj/quarter_cylinder.obj
      # axis along y: seen from +z the wall becomes a curved roof
      transform: {scale: 0.5, rotate: {axis: [1, 0, 0], degrees: 90}, translate: [-3.5, 3, 0]}
