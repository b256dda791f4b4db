# Balance by COG distance, then a held-out test split fixed by seed (docs/SPEC.md section 8).
test_fraction: 0.25  # of each outcome, drawn before balancing; train and test are balanced apart
caliper: 0.0         # metres: a scene of the rarer outcome with no match this close is dropped (0: keep all)
