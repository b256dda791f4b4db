"""What every stage script shares: argument parsing, logging, one-line errors."""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
from collections.abc import Callable, Sequence

from meansend.errors import MeansendError
from meansend.parallel import executor, start_fork_server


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


def run_stage(main: Callable[[argparse.Namespace], None], parser: argparse.ArgumentParser,
              argv: list[str] | None = None, *, worker_modules: Sequence[str] = ()) -> None:
    """Parse `argv`, run `main(args)`; a MeansendError becomes one line on stderr and exit status 2.

    A bug (any other exception) keeps its traceback and exit status 1. `main` runs inside
    `meansend.artifacts.written_together`: its outputs replace the previous run's when it
    returns, all of them, or, on any failure or interrupt, none. `worker_modules`: what
    the stage's pool workers import (the module of the function they run); given, with more
    than one worker and the local executor, a fork server is started with them before `main`
    (`meansend.parallel.start_fork_server`). A stage script's `__main__` block gives them; a
    test calling this in-process does not, and its pools spawn their workers.
    """
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s", stream=sys.stderr)
    args = parser.parse_args(argv)
    # SIGTERM unwinds as Ctrl-C does: the pool's workers are stopped and no temporary file
    # is left beside an output (the previous outputs stay, as on any failure)
    previous = signal.signal(signal.SIGTERM, _interrupted)
    try:
        if getattr(args, "workers", 0) is None:
            args.workers = default_workers()
        if args.workers is not None and args.workers < 1:
            raise MeansendError(f"--workers: must be >= 1, got {args.workers}")
        where = executor()  # a bad MEANSEND_EXECUTOR fails before any work
        if worker_modules and (getattr(args, "workers", None) or 1) > 1 and where == "local":
            start_fork_server(worker_modules)
        from meansend.artifacts import written_together  # after the fork server: pyarrow

        with written_together():  # every output replaced at the end, or none
            main(args)
    except MeansendError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    except KeyboardInterrupt:
        print("error: interrupted (the previous outputs are kept)", file=sys.stderr)
        raise SystemExit(130) from None
    finally:
        signal.signal(signal.SIGTERM, previous)


def _interrupted(signum: int, frame: object) -> None:
    raise KeyboardInterrupt
