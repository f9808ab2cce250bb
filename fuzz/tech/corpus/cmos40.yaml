# cmos40: per-component area and per-operation energy of a ~40 nm CMOS process, for the
# relative area and energy model (docs/area_energy.md). Every number is given at
# reference_bits operand bits and scaled by the run's arith.format: multipliers and
# dividers with bits^2, adders and comparators with bits, registers and SRAM per bit.
# Numbers marked "assumption" are ours, not a table's; the model ranks designs, it does
# not predict mm^2 (docs/area_energy.md says what it is good for).
name: cmos40
reference_bits: 32        # the operand width of the area_um2 and energy_pj figures below
area_um2:
  adder: 278              # 32-bit integer adder, 40 nm (Aladdin/Accelergy component tables)
  multiplier: 6350        # 32-bit integer multiplier, 40 nm (Aladdin/Accelergy component tables)
  divider: 6350           # assumption: an array divider has n^2 cells like the array multiplier
  comparator: 278         # assumption: a magnitude comparator is a subtractor (the adder)
  register_bit: 5.98      # flip-flop register per bit, 40 nm (Aladdin/Accelergy component tables)
  sram_bit: 0.6           # assumption: 6T cell ~0.24 um^2 at 40 nm, x2.5 for the periphery of small arrays
energy_pj:
  add: 0.1                # 32-bit integer add, 45 nm (Horowitz, ISSCC 2014)
  multiply: 3.1           # 32-bit integer multiply, 45 nm (Horowitz, ISSCC 2014)
  divide: 3.1             # assumption: an array divide costs about an array multiply
  compare: 0.1            # assumption: a compare is a subtract (the add)
  register_bit: 0.01      # assumption: one flip-flop write ~3 full-adder cells (0.1 pJ / 32 bits each)
  sram_bit: 0.16          # 8 KB SRAM, 64-bit access 10 pJ (Horowitz, ISSCC 2014): 10 / 64 per bit
  offchip_byte: 250       # DRAM 1.3-2.6 nJ per 64-bit access (Horowitz, ISSCC 2014): 2 nJ / 8 bytes
