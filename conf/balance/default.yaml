# Balance by COG distance, then a held-out test split fixed by seed (docs/SPEC.md section 8).
test_fraction: 0.25  # of each outcome, drawn before balancing; train and test are balanced apart
caliper: 0.0         # metres: a scene of the rarer outcome with no match this close is dropped (0: keep all)
# Objects no training scene holds: every scene with one of them goes to a second test set,
# `unseen` (balanced apart too). One object of each category, so that every category keeps
# most of its objects for training, and about 20-28% of each action's scenes are unseen
# (1/9 bases, 1/5 containers in `inside` layouts, 1/10 toys, 1/6 obstacles, 1/5 rakes):
# - pot: a container, so that `inside` (what lift and pour are about) is tested on a new
#   opening; the cup, the other candidate, is also a toy and would take two roles out at once
# - duck: the toy of the most irregular shape (a mesh), the hardest to summarise by PCA
# - fence: an obstacle built of many parts (gaps in its cloud)
# - L-hook: the rake whose head is offset from its handle
unseen_objects: [pot, duck, fence, L-hook]
