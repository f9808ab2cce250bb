# Table 1, serial algorithm with the serial CU of Fig. 12 (2 multipliers, 2 adders:
# two steps each for R_i and f_i, S = 2k(k+1)). Every other key is baseline.yaml's.
base: baseline
name: serial_serial
subdivision:
  bisecting_unit:
    unit: serial       # Table 1 column: Fig. 12 CU
