# Balance by COG distance, then a held-out test split fixed by seed (DESIGN section 7).
test_fraction: 0.25
