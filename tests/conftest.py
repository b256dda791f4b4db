"""Fixtures shared by the stage tests."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from meansend.artifacts import write_text
from meansend.config.compose import compose_params

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def tiny_params(tmp_path_factory) -> Path:
    """A params.yaml of the tiny profile, composed from conf/ as `dvc exp run` would."""
    path = tmp_path_factory.mktemp("params") / "params.yaml"
    write_text(path, compose_params(ROOT / "conf", ["profile=tiny"], plugins_path=ROOT))
    return path


@pytest.fixture(scope="session")
def ray_cluster():
    """One local Ray of two CPUs for the whole session (skipped without the `ray` extra)."""
    ray = pytest.importorskip("ray")
    os.environ.setdefault("RAY_worker_niceness", "0")  # as meansend.ray_executor.connect
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="WARNING")
    yield ray
    ray.shutdown()
