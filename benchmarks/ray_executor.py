"""Benchmark of MEANSEND_EXECUTOR=ray: its overhead over the local pool, and a two-node cluster.

`overhead`: the simulate stage's library call (`--trials` scenes of `--action`, default
profile) with the local pool and with a local Ray, at the same number of workers, in turns.
Prints trials per second of each and Ray's overhead: against its first call in the process
(as a stage pays it: Ray starts the job's workers, as the pool spawns its own) and against
its later calls (warm workers), and ray.init's seconds apart.

`cluster`: a two-node Ray cluster on this machine (`ray start --head --num-cpus 1` and a
second `ray start --address ... --num-cpus 1`), and the tiny profile's whole pipeline
(`dvc repro`) in a clone of this repository's HEAD, first with the local pool, then with
`dvc repro -f` on the cluster; prints both wall times and whether every data/**/*.parquet
is byte-identical. Every Ray process it started is stopped at the end (by process id).

`cost`: one action's per-trial stages (simulate, render, segment, featurize) on the default
profile, `--trials` scenes, run from their scripts' main functions in this process with
MEANSEND_EXECUTOR=ray (RAY_ADDRESS's cluster, else a local Ray of `--workers` CPUs); prints
each stage's seconds and the cluster's CPU-seconds per 1,000 trials (wall time x CPUs, each
stage's start included, so an upper bound for larger runs).

Usage: python benchmarks/ray_executor.py overhead [--trials 64] [--workers 2] [--rounds 2]
       python benchmarks/ray_executor.py cluster [--port 6390]
       python benchmarks/ray_executor.py cost [--trials 64] [--workers 2] [--action pull]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def overhead(args: argparse.Namespace) -> None:
    from meansend.config import load_params
    from meansend.ray_executor import connect
    from meansend.simulate import SimulateJob, simulate_trials, trials_table

    cfg = load_params(args.params)
    job = SimulateJob(cfg.seed, args.action, cfg.action(args.action), cfg.simulate)
    times: dict[str, list[float]] = {"local": [], "ray": []}
    tables = {}
    init_s = 0.0
    print(f"{'executor':<8} {'round':>5} {'seconds':>8} {'trials/s':>9}")
    for round_ in range(args.rounds):
        for executor in ("local", "ray"):
            os.environ["MEANSEND_EXECUTOR"] = executor
            if executor == "ray" and round_ == 0:
                start = time.perf_counter()
                connect(args.workers)
                init_s = time.perf_counter() - start
            start = time.perf_counter()
            results = simulate_trials(job, args.trials, workers=args.workers)
            seconds = time.perf_counter() - start
            times[executor].append(seconds)
            tables[executor] = trials_table(results)
            print(f"{executor:<8} {round_:>5} {seconds:>8.2f} {args.trials / seconds:>9.2f}")
    pool = statistics.median(times["local"])
    cold, warm = times["ray"][0], times["ray"][1:] or times["ray"]
    print(f"{args.trials} trials of {args.action}, {args.workers} workers, cpu_count "
          f"{os.cpu_count()}: ray.init {init_s:.2f} s; Ray's overhead over the pool (median "
          f"{pool:.2f} s): first call {cold / pool - 1:+.1%}, later calls "
          f"{statistics.median(warm) / pool - 1:+.1%}; same rows: "
          f"{tables['local'].equals(tables['ray'])}")


def _parquet_hashes(repo: Path) -> dict[str, str]:
    return {str(p.relative_to(repo)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((repo / "data").rglob("*.parquet"))}


def _ray_processes(temp_dir: Path) -> list:
    """This cluster's processes: those naming its temp dir, and all their descendants."""
    import psutil

    found = {}
    for proc in psutil.process_iter(["cmdline"]):
        if any(str(temp_dir) in part for part in proc.info["cmdline"] or []):
            found[proc.pid] = proc
            for child in proc.children(recursive=True):
                found[child.pid] = child
    return list(found.values())


def _stop(temp_dir: Path) -> None:
    import psutil

    procs = _ray_processes(temp_dir)
    for proc in procs:
        try:
            proc.send_signal(signal.SIGTERM)
        except psutil.NoSuchProcess:
            pass
    _, alive = psutil.wait_procs(procs, timeout=15)
    for proc in alive:
        proc.kill()
    left = _ray_processes(temp_dir)
    print(f"stopped {len(procs)} Ray processes ({len(alive)} killed), {len(left)} left")


def _timed(cmd: list[str], cwd: Path, env: dict[str, str], log: Path) -> float:
    start = time.perf_counter()
    with log.open("w") as out:
        done = subprocess.run(cmd, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): see {log}")
    return time.perf_counter() - start


def cluster(args: argparse.Namespace) -> None:
    from ray._private.services import get_node_ip_address

    work = Path(tempfile.mkdtemp(prefix="meansend-ray-"))
    repo, temp_dir = work / "repo", work / "ray"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True)
    env = {**os.environ, "PATH": f"{BIN}:{os.environ['PATH']}"}
    env.pop("MEANSEND_EXECUTOR", None)
    env.pop("RAY_ADDRESS", None)
    subprocess.run([str(BIN / "meansend"), "params", "--out", "params.yaml", "profile=tiny"],
                   cwd=repo, env=env, check=True, stdout=subprocess.DEVNULL)
    local_s = _timed([str(BIN / "dvc"), "repro"], repo, env, work / "local.log")
    local = _parquet_hashes(repo)
    print(f"local pool: dvc repro (tiny) {local_s:.1f} s, {len(local)} Parquet files")

    address = f"{get_node_ip_address()}:{args.port}"
    ray = str(BIN / "ray")
    # the workers at the stages' priority, as the pool's (meansend.ray_executor.connect)
    env.setdefault("RAY_worker_niceness", "0")
    common = ["--num-cpus", "1", "--temp-dir", str(temp_dir), "--disable-usage-stats"]
    try:
        subprocess.run([ray, "start", "--head", "--port", str(args.port),
                        "--include-dashboard=false", *common], check=True, env=env,
                       stdout=subprocess.DEVNULL)
        subprocess.run([ray, "start", "--address", address, *common], check=True, env=env,
                       stdout=subprocess.DEVNULL)
        ray_env = {**env, "MEANSEND_EXECUTOR": "ray", "RAY_ADDRESS": address}
        ray_s = _timed([str(BIN / "dvc"), "repro", "-f"], repo, ray_env, work / "ray.log")
    finally:
        _stop(temp_dir)
    on_ray = _parquet_hashes(repo)
    joined = (work / "ray.log").read_text().count("2 CPUs on 2 nodes")
    same = on_ray == local
    print(f"two-node Ray ({address}): dvc repro -f (tiny) {ray_s:.1f} s, {joined} stages joined "
          f"the 2-node cluster; Parquet byte-identical to the local run: {same} "
          f"({sum(on_ray.get(k) == v for k, v in local.items())}/{len(local)})")
    if same:
        shutil.rmtree(work, ignore_errors=True)
    else:
        print(f"logs and outputs kept in {work}")


def _stage(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"stage_{name}", ROOT / "stages" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def cost(args: argparse.Namespace) -> None:
    from meansend.config.compose import compose_params
    from meansend.ray_executor import connect
    from meansend.stage import run_stage

    os.environ["MEANSEND_EXECUTOR"] = "ray"
    work = Path(tempfile.mkdtemp(prefix="meansend-ray-cost-"))
    params = work / "params.yaml"
    params.write_text(compose_params(ROOT / "conf", [f"simulate.trials={args.trials}"],
                                     plugins_path=ROOT))
    start = time.perf_counter()
    ray = connect(args.workers)
    cpus = int(ray.cluster_resources()["CPU"])
    print(f"ray.init {time.perf_counter() - start:.1f} s, {cpus} CPUs")
    t, f = work / "trials.parquet", work / "frames.parquet"
    pts, feats = work / "points.parquet", work / "features.parquet"
    argv = {
        "simulate": ["--out", t, "--report", work / "s.json", "--rerun", work / "r-s"],
        "render": ["--trials", t, "--out", f, "--rerun", work / "r-r"],
        "segment": ["--trials", t, "--frames", f, "--out", pts, "--dropped", work / "d.parquet",
                    "--report", work / "g.json", "--rerun", work / "r-g"],
        "featurize": ["--trials", t, "--points", pts, "--out", feats, "--rerun", work / "r-f"],
    }
    total = 0.0
    for name, extra in argv.items():
        module = _stage(name)
        start = time.perf_counter()
        run_stage(module.main, module.parser(), ["--params", str(params), "--action", args.action,
                                                 "--workers", str(args.workers),
                                                 *map(str, extra)])
        seconds = time.perf_counter() - start
        total += seconds
        print(f"{name:<10} {seconds:>7.1f} s  {seconds * cpus / args.trials * 1000:>8.0f} "
              f"CPU-s per 1,000 trials")
    print(f"{'all four':<10} {total:>7.1f} s  {total * cpus / args.trials * 1000:>8.0f} "
          f"CPU-s per 1,000 trials ({args.trials} trials of {args.action}, {cpus} CPUs)")
    shutil.rmtree(work, ignore_errors=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("overhead")
    p.add_argument("--params", default="params.yaml")
    p.add_argument("--action", default="pull")
    p.add_argument("--trials", type=int, default=64)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rounds", type=int, default=2)
    p = sub.add_parser("cluster")
    p.add_argument("--port", type=int, default=6390)
    p = sub.add_parser("cost")
    p.add_argument("--action", default="pull")
    p.add_argument("--trials", type=int, default=64)
    p.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    {"overhead": overhead, "cluster": cluster, "cost": cost}[args.command](args)


if __name__ == "__main__":
    main()
