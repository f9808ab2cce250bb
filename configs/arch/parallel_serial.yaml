# Table 1, parallel algorithm (k CUs, Fig. 9) with serial CUs (Fig. 12): S = 4k.
# Every other key is baseline.yaml's.
base: baseline
name: parallel_serial
subdivision:
  bisecting_unit:
    algorithm: parallel  # Table 1 row: k CUs (Fig. 9)
    unit: serial         # Table 1 column: Fig. 12 CU
