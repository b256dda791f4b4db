"""Stage scripts as modules, for tests (stages/ is not a package, by design: thin scripts)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


def load_stage(name: str) -> ModuleType:
    """The module of `stages/<name>.py`."""
    spec = importlib.util.spec_from_file_location(f"stage_{name}", ROOT / "stages" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def stamp(params: Path, stage: str, action: str) -> dict:
    """What `stage` stamps its tables of `action` with under `params`: a test's inputs to the
    next stage carry it, as a real run's do (the stages check it)."""
    from meansend.config import load_params, stamp_params

    return stamp_params(load_params(params), stage, action)
