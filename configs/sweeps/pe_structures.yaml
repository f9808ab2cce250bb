# Issue 22 (the paper's §6 question): processing-element structures that exploit unhit
# subpatches, on the suite's workloads. The stages (Fig. 4, today's chip); the tree of §3
# (arch.subdivision.structure tree, docs/tlm.md "Subdivision tree"), L = 1, 2, 3 levels of
# 4^l PEs; the pool of P subdivision PEs sharing one queue of hit subpatches
# (arch.subdivision.structure pool, docs/tlm.md "Subdivision pool"), P = 2, 4, 8, 16, each
# with its own box and ray-box units (unit_sharing per_pe: 4 of each per PE) and with the
# pool's box_units = ray_box_units N shared through round-robin arbiters (unit_sharing
# shared, arbiter_latency 1): N = 1, 2 for P = 2 and N = 1, P/2, P for P = 4, 8, 16 (the
# issue's "box/ray-box units 1..P": the ends and the middle). Every design at one
# intersection unit and at two with arch.dispatch static and dynamic (the axis is
# meaningful only with several units). Elapsed cycles, per-PE, per-unit and per-level
# utilization, idle causes, area and energy (docs/dse.md's PE-structure section, made by
# tools/dse-studies from this sweep).
#   rbsim sweep configs/sweeps/pe_structures.yaml   (59 designs x 3 workloads; out/sweeps/pe_structures/)
# At 48x36, render.max_depth 1, on 2 cores: a few minutes (points of 0.02-2.2 s wall each,
# the slowest P = 16 at two units on the ship hull; measured on 15 of its points).
run: ../run/quick.yaml
set: {camera.width: 48, camera.height: 36, render.max_depth: 1}
workloads:
  - {scene: scenes/teaset.yaml}
  - {run: ../../scenes/nist_ftc_06.yaml}
  - {run: ../../scenes/ship_kcs.yaml}
points:
  - {arch.subdivision.structure: stages}  # Fig. 4, today's chip
  - {arch.subdivision.structure: stages, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: stages, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 1}  # 4 PEs: one unit
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 1, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 1, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 2}  # 20 PEs: 5 units
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 2, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 2, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 3}  # 84 PEs: 21 units
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 3, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 3, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2}  # 8 box, 8 ray-box units, 4 per PE
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1}  # 1 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2}  # 2 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2, arch.intersection_units: 2, arch.dispatch: dynamic}
  # The queue sized to the deepest it gets (16 entries on the tea set at P = 2..8, against the
  # default 64): the pool nearer the stages' area.
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2, arch.subdivision.pool_queue_entries: 16}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.pool_queue_entries: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4}  # 16 box, 16 ray-box units, 4 per PE
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1}  # 1 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2}  # 2 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 4}  # 4 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 4, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 4, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8}  # 32 box, 32 ray-box units, 4 per PE
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1}  # 1 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 4}  # 4 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 4, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 4, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 8, arch.subdivision.ray_box_units: 8}  # 8 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 8, arch.subdivision.ray_box_units: 8, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 8, arch.subdivision.ray_box_units: 8, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16}  # 64 box, 64 ray-box units, 4 per PE
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1}  # 1 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 8, arch.subdivision.ray_box_units: 8}  # 8 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 8, arch.subdivision.ray_box_units: 8, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 8, arch.subdivision.ray_box_units: 8, arch.intersection_units: 2, arch.dispatch: dynamic}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 16, arch.subdivision.ray_box_units: 16}  # 16 of each shared
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 16, arch.subdivision.ray_box_units: 16, arch.intersection_units: 2, arch.dispatch: static}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 16, arch.subdivision.unit_sharing: shared, arch.subdivision.box_units: 16, arch.subdivision.ray_box_units: 16, arch.intersection_units: 2, arch.dispatch: dynamic}
