"""meansend.stage.run_stage: how a stage's process ends, run as a script (as DVC runs it) or from a test."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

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
