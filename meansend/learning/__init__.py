"""The learner (DESIGN section 7): balance by COG distance, learning curves, metrics, phi.

The stages `balance`, `train`, `evaluate` and `correlate` are thin scripts over these
modules: `spaces` (reading features into state-space matrices), `balance`, `estimators`,
`curves` (learning curves and final models), `metrics`, `evaluate`, `correlate`, `figures`,
and `synthetic` (feature tables with a known answer, for tests and benchmarks).
"""
