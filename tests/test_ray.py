"""MEANSEND_EXECUTOR=ray: the fan-out stages on Ray give the local pool's outputs byte for byte,
survive a killed worker, leave no partial output, and fail in one line without a cluster.

One local Ray (two CPUs, no dashboard: the session's `ray_cluster` of conftest.py) serves
the tests, as Ray's testing guide advises: starting one costs seconds. A Ray with one
worker is the one a stage starts itself, in a child process (a process joins one Ray).
"""

from __future__ import annotations

import functools
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from stage_chain import PARQUET, STAGES, run_chain, stage_argv
from stage_scripts import load_stage

from meansend.config.compose import compose_params
from meansend.errors import MeansendError
from meansend.stage import run_stage

ray = pytest.importorskip("ray")

ROOT = Path(__file__).resolve().parents[1]
ACTION = "pull"
# 12 scenes of the tiny profile: segment keeps 8, balance a test split of 2, train 8 fits.
TRIALS = 12


@pytest.fixture(scope="module", autouse=True)
def chunk_functions_by_value():
    """The fault-injecting chunk functions below live in this module, which Ray's workers
    cannot import: they travel by value."""
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield
    ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def params(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("ray") / "params.yaml"
    path.write_text(compose_params(ROOT / "conf", ["profile=tiny", f"simulate.trials={TRIALS}"],
                                   plugins_path=ROOT))
    return path


@pytest.fixture(scope="module")
def local(params) -> Path:
    """The chain's outputs with the local executor (in this process: one worker)."""
    out = params.parent / "local"
    env = {k: os.environ.pop(k) for k in ("MEANSEND_EXECUTOR",) if k in os.environ}
    try:
        run_chain(params, out, ACTION, workers=1)
    finally:
        os.environ.update(env)
    return out


def on_ray(monkeypatch) -> None:
    monkeypatch.setenv("MEANSEND_EXECUTOR", "ray")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)


def small_chunks(monkeypatch, size: int = 3) -> None:
    """Chunks of `size` items in every fan-out, so that both workers take part."""
    from meansend import parallel

    imap = parallel.imap_chunks

    def imap_small(fn, items, **kw):
        return imap(fn, items, **{**kw, "chunk_size": size})

    for module in ("meansend.parallel", "meansend.render", "meansend.segmentation"):
        monkeypatch.setattr(f"{module}.imap_chunks", imap_small)
    monkeypatch.setattr("meansend.segmentation.SCENES_PER_CHUNK", size)


def assert_same_outputs(a: Path, b: Path, stages=STAGES) -> None:
    for stage in stages:
        for name in PARQUET[stage]:
            assert (a / name).read_bytes() == (b / name).read_bytes(), f"{stage}: {name} differs"
    if "train" in stages:
        assert (a / "curve.csv").read_text() == (b / "curve.csv").read_text()


def test_the_chain_on_ray_with_two_workers_is_the_local_one_byte_for_byte(
        ray_cluster, local, params, monkeypatch):
    on_ray(monkeypatch)
    small_chunks(monkeypatch)
    out = params.parent / "ray-2"
    run_chain(params, out, ACTION, workers=2)
    assert_same_outputs(local, out)
    assert ray_cluster.cluster_resources()["CPU"] == 2


def test_a_stage_starts_a_one_worker_ray_of_its_own_with_the_same_outputs(local, params):
    env = {**os.environ, "MEANSEND_EXECUTOR": "ray", "PYTHONPATH": str(ROOT / "tests")}
    env.pop("RAY_ADDRESS", None)
    out = params.parent / "ray-1"
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "stage_chain.py"), str(params),
                           str(out), ACTION, "1"], env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "ray: a local cluster, 1 CPUs on 1 nodes" in done.stderr
    assert_same_outputs(local, out)


def _die_once(marker: str, scene_id: int, chunk_fn, job, trials):
    """render_chunk, but the first worker to get scene `scene_id` kills itself (SIGKILL)."""
    if any(int(t["scene_id"]) == scene_id for t in trials) and not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return chunk_fn(job, trials)


def _fail_at(scene_id: int, chunk_fn, job, trials):
    if any(int(t["scene_id"]) == scene_id for t in trials):
        raise MeansendError(f"scene {scene_id}: cannot be rendered")
    return chunk_fn(job, trials)


def render(params: Path, out: Path) -> None:
    module = load_stage("render")
    run_stage(module.main, module.parser(), stage_argv("render", params, out, ACTION, 2))


def test_a_worker_killed_mid_stage_is_retried_and_the_frames_are_the_same(
        ray_cluster, local, params, monkeypatch, tmp_path):
    from meansend.render import render_chunk

    on_ray(monkeypatch)
    small_chunks(monkeypatch)
    marker = tmp_path / "killed"
    monkeypatch.setattr("meansend.render.render_chunk",
                        functools.partial(_die_once, str(marker), 6, render_chunk))
    (tmp_path / "trials.parquet").write_bytes((local / "trials.parquet").read_bytes())
    render(params, tmp_path)
    assert marker.exists() and int(marker.read_text()) != os.getpid()  # a worker died
    assert (tmp_path / "frames.parquet").read_bytes() == (local / "frames.parquet").read_bytes()


def test_a_stage_failing_on_ray_leaves_its_earlier_output_and_no_partial_one(
        ray_cluster, local, params, monkeypatch, tmp_path, capsys):
    from meansend.render import render_chunk

    on_ray(monkeypatch)
    small_chunks(monkeypatch)
    monkeypatch.setattr("meansend.render.render_chunk",
                        functools.partial(_fail_at, 9, render_chunk))
    (tmp_path / "trials.parquet").write_bytes((local / "trials.parquet").read_bytes())
    (tmp_path / "frames.parquet").write_bytes(b"the frames of an earlier run")
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(SystemExit) as exit_info:
        render(params, tmp_path)
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == "error: scene 9: cannot be rendered"
    assert (tmp_path / "frames.parquet").read_bytes() == b"the frames of an earlier run"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "rerun-render") == before


def simulate_stage(params: Path, out: Path) -> None:
    module = load_stage("simulate")
    run_stage(module.main, module.parser(), stage_argv("simulate", params, out, ACTION, 1))


def test_an_unknown_executor_is_a_one_line_error(params, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("MEANSEND_EXECUTOR", "dask")
    with pytest.raises(SystemExit) as exit_info:
        simulate_stage(params, tmp_path)
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == ("error: MEANSEND_EXECUTOR: expected one of local, "
                                               "ray, got 'dask'")
    assert not (tmp_path / "trials.parquet").exists()


def test_ray_not_installed_is_a_one_line_error(params, monkeypatch, tmp_path, capsys):
    on_ray(monkeypatch)
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(SystemExit) as exit_info:
        simulate_stage(params, tmp_path)
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == (
        "error: MEANSEND_EXECUTOR=ray: Ray is not installed (pip install 'meansend[ray]')")


def test_an_unreachable_ray_address_is_a_one_line_error_not_a_hang(params, tmp_path):
    env = {**os.environ, "MEANSEND_EXECUTOR": "ray", "RAY_ADDRESS": "127.0.0.1:1"}
    argv = stage_argv("simulate", params, tmp_path, ACTION, 1)
    done = subprocess.run([sys.executable, str(ROOT / "stages" / "simulate.py"), *argv], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "error: RAY_ADDRESS: no Ray cluster reachable at 127.0.0.1:1"), done.stderr
    assert not (tmp_path / "trials.parquet").exists()


def _double(chunk: list[int]) -> list[int]:
    return [2 * x for x in chunk]


def test_ray_keeps_two_chunks_per_cpu_in_flight_and_yields_them_in_order(ray_cluster, monkeypatch):
    from meansend.parallel import imap_chunks

    on_ray(monkeypatch)
    taken: list[int] = []

    def items():
        for i in range(40):
            taken.append(i)
            yield i

    results = imap_chunks(_double, items(), workers=2, desc="t", chunk_size=3, total=40)
    assert next(results) == [0, 2, 4]
    # 2 CPUs x 2 chunks of 3 sent before the first result, and one more chunk after it
    assert len(taken) == (2 * 2 + 1) * 3
    assert [x for chunk in results for x in chunk] == [2 * i for i in range(3, 40)]
