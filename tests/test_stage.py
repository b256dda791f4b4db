"""meansend.stage.run_stage: how a stage's process ends, run as a script (as DVC runs it) or from a test."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from meansend.stage import run_stage, stage_parser

# A stage script: it writes its output, logs one line, and stands for a library that registers
# an exit handler (as rerun does) and for module state that the interpreter's teardown
# finalises (its __del__ writes a file): every exit is Python's own.
SCRIPT = textwrap.dedent("""
    import atexit, logging, sys
    from pathlib import Path
    from meansend.errors import MeansendError
    from meansend.stage import run_stage, stage_parser

    HERE = Path(sys.argv[0]).parent

    class Finalised:
        def __del__(self):
            (HERE / "torn-down").write_text("yes")

    STATE = Finalised()

    def main(args):
        atexit.register(lambda: (HERE / "library-exit-handler").write_text("ran"))
        if args.fail == "meansend":
            raise MeansendError("params.yaml: simulate.trials: expected an integer")
        if args.fail == "bug":
            raise RuntimeError("a bug")
        with open(HERE / "out.txt", "w") as f:
            f.write("written")
        logging.getLogger("toy").info("wrote out.txt")

    def parser():
        p = stage_parser(__doc__, action=False)
        p.add_argument("--fail", default="")
        return p

    if __name__ == "__main__":
        run_stage(main, parser())
""")


def _run(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    script = tmp_path / "toy_stage.py"
    script.write_text(SCRIPT)
    return subprocess.run([sys.executable, str(script), "--workers", "1", *args],
                          capture_output=True, text=True, timeout=120)


def test_a_successful_script_exits_0_after_its_exit_handlers_and_teardown(tmp_path):
    done = _run(tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "out.txt").read_text() == "written"
    assert "toy: wrote out.txt" in done.stderr
    assert (tmp_path / "library-exit-handler").read_text() == "ran"
    assert (tmp_path / "torn-down").exists()


def test_a_meansend_error_is_one_line_and_exit_status_2_with_the_usual_exit(tmp_path):
    done = _run(tmp_path, "--fail", "meansend")
    assert done.returncode == 2
    assert done.stderr.strip() == "error: params.yaml: simulate.trials: expected an integer"
    assert (tmp_path / "library-exit-handler").exists()
    assert (tmp_path / "torn-down").exists()
    assert not (tmp_path / "out.txt").exists()


def test_a_bug_keeps_its_traceback_and_exit_status_1(tmp_path):
    done = _run(tmp_path, "--fail", "bug")
    assert done.returncode == 1
    assert "RuntimeError: a bug" in done.stderr
    assert (tmp_path / "torn-down").exists()


def test_called_from_a_test_it_returns():
    ran = []
    parser = stage_parser("a stage called in-process", action=False)
    assert run_stage(lambda args: ran.append(args.workers), parser, ["--workers", "3"]) is None
    assert ran == [3]


# A stage script whose pool workers report where they ran and what they had imported before
# their chunk came: `json.tool` stands for a worker module (the script does not import it).
POOL_SCRIPT = textwrap.dedent("""
    import json, os, sys
    from meansend.parallel import map_chunks
    from meansend.stage import run_stage, stage_parser

    def where(chunk):
        return [[x * x, "json.tool" in sys.modules, os.getpid(), os.getppid()] for x in chunk]

    def main(args):
        rows = map_chunks(where, range(24), workers=args.workers, desc="t", chunk_size=3)
        print(json.dumps({"pid": os.getpid(), "rows": rows}))

    if __name__ == "__main__":
        run_stage(main, stage_parser("pool", action=False), worker_modules=("json.tool",))
""")


def _run_pool(tmp_path: Path, workers: int) -> dict:
    script = tmp_path / "pool_stage.py"
    script.write_text(POOL_SCRIPT)
    done = subprocess.run([sys.executable, str(script), "--workers", str(workers)],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_a_stage_forks_its_workers_from_a_server_that_imported_their_modules(tmp_path):
    one, two = _run_pool(tmp_path, 1), _run_pool(tmp_path, 2)
    squares = [x * x for x in range(24)]
    assert [r[0] for r in one["rows"]] == [r[0] for r in two["rows"]] == squares
    # one worker: every chunk in the stage's own process, and no server started
    assert {r[2] for r in one["rows"]} == {one["pid"]}
    assert not any(r[1] for r in one["rows"])
    # two: in other processes, whose parent is the fork server (a spawned worker's would be
    # the stage), started with the module already imported
    assert two["pid"] not in {r[2] for r in two["rows"]}
    assert two["pid"] not in {r[3] for r in two["rows"]}
    assert all(r[1] for r in two["rows"])


# A stage that writes its output through `atomic_path` while its pool works slowly; each
# worker notes its pid when its first chunk starts.
SLOW_SCRIPT = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path
    from meansend.artifacts import atomic_path
    from meansend.parallel import map_chunks
    from meansend.stage import run_stage, stage_parser

    def slow(chunk):
        Path(f"worker-{os.getpid()}").touch()
        time.sleep(0.2)
        return chunk

    def main(args):
        with atomic_path("out.txt") as tmp:
            tmp.write_text("partial")
            map_chunks(slow, range(400), workers=args.workers, desc="t", chunk_size=1)
            tmp.write_text("done")

    if __name__ == "__main__":
        run_stage(main, stage_parser("slow", action=False), worker_modules=("time",))
""")


@pytest.mark.parametrize("how", ["SIGTERM", "SIGINT to the process group"])
def test_an_interrupted_stage_says_so_in_one_line_and_leaves_nothing_behind(tmp_path, how):
    import os
    import signal
    import time

    (tmp_path / "slow_stage.py").write_text(SLOW_SCRIPT)
    (tmp_path / "out.txt").write_text("previous")
    # Ctrl-C as a terminal's foreground job gets it: a test runner started in the background
    # (nohup, `cmd &` without job control) ignores SIGINT, and so would the stage it starts
    stage = subprocess.Popen([sys.executable, "slow_stage.py", "--workers", "2"], cwd=tmp_path,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    while len(list(tmp_path.glob("worker-*"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    workers = [int(p.name.split("-")[1]) for p in tmp_path.glob("worker-*")]
    assert len(workers) == 2, stage.communicate(timeout=60)
    if how == "SIGTERM":
        stage.send_signal(signal.SIGTERM)
    else:
        os.killpg(stage.pid, signal.SIGINT)
    _, err = stage.communicate(timeout=60)
    assert stage.returncode == 130, err
    assert err.strip() == "error: interrupted (the previous outputs are kept)", err
    assert "Traceback" not in err, err
    assert (tmp_path / "out.txt").read_text() == "previous"
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith("worker-")) == [
        "out.txt", "slow_stage.py"]
    time.sleep(1.0)  # the pool's workers end after their chunk
    for pid in workers:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
