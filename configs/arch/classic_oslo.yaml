# Table 2, classic Oslo algorithm (Fig. 5): the CU has 2 multipliers, 2 adders and a
# divider (1D + 1M per update). Run it with intersect.oslo = classic so the arithmetic
# matches the hardware. Every other key is baseline.yaml's.
base: baseline
name: classic_oslo
subdivision:
  bisecting_unit:
    unit: classic      # Table 2: Fig. 5 CU with a divider
