# Study 2 (docs/dse.md): stack caching, the paper's section 6 question. On-chip entries
# (high watermark = entries), block size, prefetch (low watermark) and off-chip latency
# against spill/fill traffic, stall cycles and (with the area model) area, at depths where
# the stacks overflow: intersect.max_depth 12 and 16 with adaptive depth off (every ray
# subdivides to the cap, so overlapping boxes fill the stacks). What is the smallest
# on-chip stack that costs < 1 % cycles against the 16/64-entry baseline?
# The depth is the workload's (each of the suite's models at depth 12 and at 16: a front
# never mixes depths); a stack's watermarks must lie within its entries, so each point
# names its stack shape whole (a grid would cross entries with watermarks that do not fit).
# Issue 22 item 4 adds the schemes a designer would try at the long latency, with the same
# on-chip entries (so the same area: the swap policy adds no storage, docs/tlm.md):
# background spill (a free slot above the high watermark: the push does not wait for the
# block it spills), watermark prefetch of 1 or 2 entries (block_entries), both together,
# and the double-buffered swap (halves of H entries: blocks of H, a free slot above the
# high watermark, the bottom half refilled when a pop leaves fewer than H on chip), and on
# demand with empty_pop drop (a pop on an empty chip moves the pointer and reads nothing),
# and the two schemes that store no control points off chip: the path-only spill
# (control_point_stack.spill recompute: a spilled entry is dropped and rebuilt from the
# root patch along its path on the bisecting units, the AT&T preorder idea) and the
# preorder traversal without a control-point stack (spill preorder: every entry rebuilt;
# its onchip_entries then size nothing, only the path stack's do).
#   rbsim sweep configs/sweeps/stack_caching.yaml   (32 designs x 8 workloads; out/sweeps/stack_caching/)
run: ../run/quick.yaml
set: {camera.width: 48, camera.height: 36, skip.adaptive_depth: false}
workloads:
  - {scene: scenes/teaset.yaml, name: teaset_d12, set: {intersect.max_depth: 12}}
  - {run: ../../scenes/nist_ftc_06.yaml, name: nist_ftc_06_d12, set: {intersect.max_depth: 12}}
  - {run: ../../scenes/bearing.yaml, name: bearing_d12, set: {intersect.max_depth: 12}}
  - {run: ../../scenes/ship_kcs.yaml, name: ship_kcs_d12, set: {intersect.max_depth: 12}}
  - {scene: scenes/teaset.yaml, name: teaset_d16, set: {intersect.max_depth: 16}}
  - {run: ../../scenes/nist_ftc_06.yaml, name: nist_ftc_06_d16, set: {intersect.max_depth: 16}}
  - {run: ../../scenes/bearing.yaml, name: bearing_d16, set: {intersect.max_depth: 16}}
  - {run: ../../scenes/ship_kcs.yaml, name: ship_kcs_d16, set: {intersect.max_depth: 16}}
# suite.csv normalises to the 16/64-entry stacks at off-chip latency 20.
baseline: {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 16}
points:
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 1, arch.control_point_stack.high_watermark: 1, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 4, arch.path_stack.high_watermark: 4, arch.path_stack.block_entries: 1}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 4, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 16, arch.path_stack.block_entries: 4}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 8, arch.control_point_stack.high_watermark: 8, arch.control_point_stack.block_entries: 2, arch.path_stack.onchip_entries: 32, arch.path_stack.high_watermark: 32, arch.path_stack.block_entries: 8}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 16, arch.control_point_stack.high_watermark: 16, arch.control_point_stack.block_entries: 4, arch.path_stack.onchip_entries: 64, arch.path_stack.high_watermark: 64, arch.path_stack.block_entries: 16}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 1, arch.control_point_stack.high_watermark: 1, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 4, arch.path_stack.high_watermark: 4, arch.path_stack.block_entries: 1}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 4, arch.control_point_stack.block_entries: 1, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 16, arch.path_stack.block_entries: 4}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 8, arch.control_point_stack.high_watermark: 8, arch.control_point_stack.block_entries: 2, arch.path_stack.onchip_entries: 32, arch.path_stack.high_watermark: 32, arch.path_stack.block_entries: 8}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 16, arch.control_point_stack.high_watermark: 16, arch.control_point_stack.block_entries: 4, arch.path_stack.onchip_entries: 64, arch.path_stack.high_watermark: 64, arch.path_stack.block_entries: 16}
  # Prefetch (a low watermark: refill before the stack runs dry) at the long latency.
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 1, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2, arch.path_stack.low_watermark: 2}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 2, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3, arch.path_stack.low_watermark: 4}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 4, arch.control_point_stack.block_entries: 2, arch.control_point_stack.low_watermark: 2, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 16, arch.path_stack.block_entries: 4, arch.path_stack.low_watermark: 4}
  # Background spill: one free slot above the high watermark (cp and path stacks alike).
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 1, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 0, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 7, arch.path_stack.block_entries: 2, arch.path_stack.low_watermark: 0}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 0, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 11, arch.path_stack.block_entries: 3, arch.path_stack.low_watermark: 0}
  # Prefetch of one entry at low watermark 3 of 4 (against 2 entries at 2, above).
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 4, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 3, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 16, arch.path_stack.block_entries: 4, arch.path_stack.low_watermark: 4}
  # Background spill with prefetch of one entry.
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 1, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 11, arch.path_stack.block_entries: 3, arch.path_stack.low_watermark: 4}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.low_watermark: 2, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 15, arch.path_stack.block_entries: 4, arch.path_stack.low_watermark: 4}
  # Double-buffered: two halves of 2 entries (blocks of 2, refill when a pop leaves 1).
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 2, arch.control_point_stack.low_watermark: 2, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 15, arch.path_stack.block_entries: 8, arch.path_stack.low_watermark: 8}
  # On demand, a pop on an empty chip reading nothing (arch empty_pop: drop).
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.empty_pop: drop, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.empty_pop: drop, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 4, arch.control_point_stack.high_watermark: 4, arch.control_point_stack.block_entries: 1, arch.control_point_stack.empty_pop: drop, arch.path_stack.onchip_entries: 16, arch.path_stack.high_watermark: 16, arch.path_stack.block_entries: 4}
  # Path-only spill (recompute) and preorder (no control-point stack) where the 2- and
  # 3-entry stacks spill, at both latencies (the path stack still swaps off chip).
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: recompute, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: recompute, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: recompute, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: recompute, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: preorder, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 20, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: preorder, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 2, arch.control_point_stack.high_watermark: 2, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: preorder, arch.path_stack.onchip_entries: 8, arch.path_stack.high_watermark: 8, arch.path_stack.block_entries: 2}
  - {arch.offchip_memory.latency_cycles: 80, arch.control_point_stack.onchip_entries: 3, arch.control_point_stack.high_watermark: 3, arch.control_point_stack.block_entries: 1, arch.control_point_stack.spill: preorder, arch.path_stack.onchip_entries: 12, arch.path_stack.high_watermark: 12, arch.path_stack.block_entries: 3}
