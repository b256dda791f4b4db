# phi between predicted success and each relation, on the test scenes (DESIGN section 7).
space: 2d       # the state space whose final model's predictions are correlated
threshold: 0.5  # predicted success is P(success) >= threshold
