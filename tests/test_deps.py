"""Each stage's code deps in its dvc.yaml cover every module of meansend it imports.

The import closure is derived statically (tests/import_closure.py) from the stage's script,
so a new import, or a module that starts importing another, fails here, naming the stage and
the module, instead of leaving `dvc repro` to report a stale pipeline as up to date.
"""

from __future__ import annotations

from pathlib import PurePosixPath

import pytest
import yaml
from import_closure import ROOT, import_closure

# What every stage runs on, imported or not: params loading, artifacts, seeding, the pool.
FOUNDATION = ["meansend/__init__.py", "meansend/errors.py", "meansend/config/__init__.py",
              "meansend/config/root.py", "meansend/seeding.py", "meansend/artifacts.py",
              "meansend/parallel.py", "meansend/stage.py"]


def _stages() -> dict[str, tuple[str, list[str]]]:
    """Every stage as name -> (its script, its code deps), from the root and per-step dvc.yaml."""
    out = {}
    for path in [ROOT / "dvc.yaml", *sorted(ROOT.glob("pipeline/*/dvc.yaml"))]:
        for name, stage in yaml.safe_load(path.read_text())["stages"].items():
            body = stage.get("do", stage)
            script = body["cmd"].split()[1]
            deps = [d for d in body["deps"] if not d.startswith("${")]
            out[f"{path.relative_to(ROOT)}:{name}"] = (script, deps)
    return out


STAGES = _stages()


def _covered(module: PurePosixPath, deps: list[str]) -> bool:
    return any(module == PurePosixPath(d) or PurePosixPath(d) in module.parents for d in deps)


def test_every_stage_script_is_a_stage():
    scripts = {script for script, _ in STAGES.values()}
    assert scripts == {f"stages/{p.name}" for p in (ROOT / "stages").glob("*.py")}


@pytest.mark.parametrize("stage", sorted(STAGES))
def test_code_deps_cover_the_import_closure(stage):
    script, deps = STAGES[stage]
    assert script in deps, f"{stage}: its script {script} is not in its deps"
    for dep in deps:
        assert (ROOT / dep).exists(), f"{stage}: dep {dep} does not exist"
    closure = sorted(PurePosixPath(p.as_posix()) for p in import_closure(ROOT / script))
    needed = closure + [PurePosixPath(p) for p in FOUNDATION]
    missing = [str(m) for m in needed if not _covered(m, deps)]
    assert not missing, f"{stage}: deps miss {', '.join(missing)}"


def test_the_closure_follows_imports_inside_functions():
    # render imports everything inside main(); the closure must see through that
    closure = {p.as_posix() for p in import_closure(ROOT / "stages" / "render.py")}
    assert {"meansend/simulate.py", "meansend/recording/camera.py",
            "meansend/actions/__init__.py", "meansend/world/scene.py"} <= closure
