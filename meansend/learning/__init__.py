"""The learner (docs/SPEC.md section 8): balance by COG distance, learning curves, metrics, phi.

The stages `balance`, `train`, `evaluate` and `correlate` are thin scripts over these
modules: `spaces` (features as state-space matrices), `balance`, `estimators`, `curves`
(learning curves), `models` (final models and their predictions), `metrics` (scores,
calibration, bootstrap), `evaluate`, `claims` (the paper's findings from paired intervals),
`correlate`, `figures` and `seeds` (the synthetic feature tables of the tests and
benchmarks are in tests/fixtures). `learning_curves.vega.json` is the DVC plot template of evaluate's
`curves.csv`.
"""
