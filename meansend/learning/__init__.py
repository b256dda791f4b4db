"""The learner (docs/SPEC.md section 8): balance by COG distance, learning curves, metrics, phi.

The stages `balance`, `train`, `evaluate` and `correlate` are thin scripts over these
modules: `spaces` (features as state-space matrices), `balance`, `estimators`, `curves`
(learning curves), `models` (final models and their predictions), `metrics`, `evaluate`,
`correlate`, `figures`, `seeds`, and `synthetic` (feature tables with a known answer, for
tests and benchmarks). `learning_curves.vega.json` is the DVC plot template of evaluate's
`curves.csv`.
"""
