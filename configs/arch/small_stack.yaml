# Baseline datapath with tiny on-chip stacks so that deep subdivisions spill to and
# fill from off-chip memory (exercises the swap model of §6). Every other key is
# baseline.yaml's.
base: baseline
name: small_stack
control_point_stack: {onchip_entries: 2, block_entries: 1, high_watermark: 2}
path_stack:
  onchip_entries: 8
  block_entries: 4
  high_watermark: 8
  low_watermark: 2    # prefetch a block when fewer than 2 entries remain on chip
