# The paper's chosen design (§5, Table 1): the serial subdivision algorithm (one
# computational unit per bisecting unit, Fig. 10) built from the parallel computational
# unit of Fig. 11 (6 multipliers, 2 adders; one (R_i, f_i) update per step), running the
# modified Oslo algorithm (Fig. 6). Every key is spelled out; see docs/tlm.md.
name: baseline
clock_mhz: 20          # a 1987 2-um CMOS process
quantum_ns: 100000     # LT quantum keeper (no LT result depends on it: docs/tlm.md)
intersection_units: 1  # copies of controller + stacks + subdivision unit (1..16)
max_order: 5            # register capacity: order k, l <= 5 (paper §5)
max_net: 5              # and 5 x 5 control points; larger nets are split by the host
tech: cmos40            # area and energy model: configs/tech/cmos40.yaml (docs/area_energy.md)
host_interface:
  bus_bytes: 4
  access_cycles: 2
  patch_cache_entries: 0   # root patches kept on chip per unit (LRU); 0 = none
controller:
  state_cycles: 1
subdivision:
  structure: stages  # Fig. 4's subdivision in stages; tree: §3's levels of PEs; pool: PEs sharing a queue of hit subpatches
  pes: 4             # pool only: subdivision PEs per intersection unit
  pool_order: nearest  # pool only: an idle PE takes the nearest pending subpatch (or depth_first)
  pool_queue_entries: 64  # pool, tree: work-queue entries in the stacks' storage
  tree_levels: 2     # tree only: levels of PEs, 4^l PEs at level l
  box_units: 4       # one box unit per quadrant (Fig. 7); 2 or 1 = shared by the quadrants
  ray_box_units: 4   # likewise the ray-box units
  bisecting_unit:
    algorithm: serial  # Table 1 row: one CU (Fig. 10)
    unit: parallel     # Table 1 column: Fig. 11 CU
    cus: 0             # 0 = resolved: 1 CU for the serial algorithm, k for the parallel
    lanes: 4
    mul_latency: 3
    add_latency: 1
    div_latency: 12
    cmp_latency: 1
    pipelined: true
    precomputed_knots: true   # bisection inserts a fixed midpoint: a, b, c from a table
    load_path: through_cu     # round 0 loads go through the CU (the paper's accounting)
    move_cycles: 1            # a copied control point is a register move
    accounting: cycles        # time bisections by the cycle schedule (or paper steps)
  box_unit:
    divide_cycles: 12
    compare_cycles: 1
    pipelined: true
  ray_box_unit:
    cycles: 6
  sorter:
    cycles_per_compare: 1
control_point_stack:
  onchip_entries: 16
  block_entries: 4
  high_watermark: 16
  low_watermark: 0
  offchip_base: 0
  empty_pop: fill
  spill: store
path_stack:
  onchip_entries: 64
  block_entries: 16
  high_watermark: 64
  low_watermark: 0
  offchip_base: 8388608
  empty_pop: fill
offchip_memory:
  size_bytes: 16777216
  latency_cycles: 20
  bytes_per_cycle: 4
