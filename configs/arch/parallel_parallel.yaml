# Table 1, parallel algorithm (k CUs, Fig. 9) with parallel CUs (Fig. 11): S = k.
# Every other key is baseline.yaml's.
base: baseline
name: parallel_parallel
subdivision:
  bisecting_unit:
    algorithm: parallel  # Table 1 row: k CUs (Fig. 9)
