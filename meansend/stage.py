"""What every stage script shares: argument parsing, logging, one-line errors."""

from __future__ import annotations

import argparse
import atexit
import logging
import os
import sys
from collections.abc import Callable

from meansend.errors import MeansendError
from meansend.parallel import executor


def default_workers() -> int:
    """Worker processes: env MEANSEND_WORKERS, else all cores. Not a param: outputs never depend on it."""
    value = os.environ.get("MEANSEND_WORKERS")
    if value is None:
        return os.cpu_count() or 1
    if not value.isdigit() or int(value) < 1:
        raise MeansendError(f"MEANSEND_WORKERS: expected a positive integer, got {value!r}")
    return int(value)


def stage_parser(description: str, *, action: bool = True) -> argparse.ArgumentParser:
    """A parser with the arguments every stage takes: --params, --workers and (per action) --action."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--params", default="params.yaml", help="the composed params file")
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes (default: env MEANSEND_WORKERS, else all cores)")
    if action:
        parser.add_argument("--action", required=True, help="the action's name in params.actions")
    return parser


_succeeded = False  # this process's stage ran to its end (see `_exit_without_teardown`)


def _exit_without_teardown() -> None:
    """The last exit handler of a stage's process: after a success, end it with `os._exit(0)`.

    The exit handlers of the libraries the stage imported (rerun's shutdown, multiprocessing's)
    have run by then, since it was registered before them; what it skips is the interpreter's
    teardown of every module, which took 0.15-0.75 s a stage here (train's 0.4 s): in the
    tiny profile, about as long as many stages' work. mypy ends its runs with `os._exit`
    for the same reason.
    """
    if not _succeeded:
        return  # a failure exits as Python would, with its status
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def run_stage(main: Callable[[argparse.Namespace], None], parser: argparse.ArgumentParser,
              argv: list[str] | None = None) -> None:
    """Parse `argv`, run `main(args)`; a MeansendError becomes one line on stderr and exit status 2.

    When `main` is the program's (the stage's script was run, as DVC does), a success ends the
    process without the interpreter's teardown (`_exit_without_teardown`); every output is
    written and closed by then. Called from a test (the script imported as a module), it returns.
    """
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s", stream=sys.stderr)
    args = parser.parse_args(argv)
    if main.__module__ == "__main__":
        atexit.register(_exit_without_teardown)  # before main imports the libraries
    try:
        if getattr(args, "workers", 0) is None:
            args.workers = default_workers()
        if args.workers is not None and args.workers < 1:
            raise MeansendError(f"--workers: must be >= 1, got {args.workers}")
        executor()  # a bad MEANSEND_EXECUTOR fails before any work
        main(args)
    except MeansendError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    global _succeeded
    _succeeded = True
