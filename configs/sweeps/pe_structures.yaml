# Issue 22 (the paper's §6 question): processing-element structures that exploit unhit
# subpatches. The stages (Fig. 4, today's chip) against the pool of P subdivision PEs
# sharing one queue of hit subpatches (arch.subdivision.structure pool, docs/tlm.md
# "Subdivision pool"), P = 2, 4, 8, and the tree of §3 (arch.subdivision.structure tree,
# docs/tlm.md "Subdivision tree"), L = 1, 2, 3 levels of 4^l PEs: elapsed cycles, per-PE and
# per-level utilization and, with the area model, area and energy. The stack-caching
# schemes are not here yet.
#   rbsim sweep configs/sweeps/pe_structures.yaml   (8 designs x 2 workloads; out/sweeps/pe_structures/)
run: ../run/quick.yaml
set: {camera.width: 48, camera.height: 36, render.max_depth: 1}
workloads:
  - {scene: ../../scenes/teapot.yaml}
  - {run: ../../scenes/nist_ftc_06.yaml}
points:
  - {arch.subdivision.structure: stages}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 1}  # the queue alone, no parallelism
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 2}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 4}
  - {arch.subdivision.structure: pool, arch.subdivision.pes: 8}
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 1}  # 4 PEs: one unit
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 2}  # 20 PEs: 5 units
  - {arch.subdivision.structure: tree, arch.subdivision.tree_levels: 3}  # 84 PEs: 21 units
