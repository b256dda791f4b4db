space: 2d  # the state space whose predictions are correlated with the relations
