"""The `meansend` command: compose params, check them, open recordings in the Rerun viewer."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from meansend.errors import MeansendError


def _params(args: argparse.Namespace) -> None:
    import yaml

    from meansend.artifacts import write_text
    from meansend.config import Config, to_dataclass
    from meansend.config.compose import compose_params, key_diff

    text = compose_params(args.conf, args.overrides)
    # Composition validates already (hydra_schema); again here, so nothing invalid is written.
    composed = yaml.safe_load(text)
    to_dataclass(Config, composed, "", complete=True)
    out = Path(args.out)
    if args.check:
        if not out.is_file():
            raise MeansendError(f"{out}: no such file (run `meansend params`)")
        try:
            current = yaml.safe_load(out.read_text(encoding="utf-8"))
        except yaml.YAMLError:
            raise MeansendError(f"{out}: not valid YAML (run `meansend params`)") from None
        differ = key_diff(current, composed, (str(out), f"{args.conf}/"))
        if differ:
            more = f" (and {len(differ) - 1} more)" if len(differ) > 1 else ""
            raise MeansendError(f"{out}: out of date with {args.conf}/: {differ[0]}{more} "
                                f"(run `meansend params`)")
        if out.read_text(encoding="utf-8") != text:
            raise MeansendError(f"{out}: same values as {args.conf}/ but not as composed "
                                f"(run `meansend params`)")
        print(f"{out} agrees with {args.conf}/")
        return
    write_text(out, text)
    print(f"wrote {out}")


def _view(args: argparse.Namespace) -> None:
    from meansend.recording.viewer import open_viewer

    open_viewer(args.action, scene=args.scene, rerun_dir=args.rerun_dir, params=args.params,
                dry_run=args.print_command, save=args.save)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="meansend",
        description="Learning preconditions of means-end actions. The pipeline runs with "
        "`dvc repro`; these commands help around it.")
    sub = parser.add_subparsers(dest="command", required=True)

    params = sub.add_parser("params", help="compose conf/ into params.yaml (as `dvc exp run` does)")
    params.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. profile=tiny")
    params.add_argument("--conf", default="conf", help="the Hydra config directory")
    params.add_argument("--out", default="params.yaml", help="the params file to write")
    params.add_argument("--check", action="store_true",
                        help="only check that the params file agrees with conf/")
    params.set_defaults(func=_params)

    view = sub.add_parser("view", help="open an action's recordings, every layer, in the Rerun viewer")
    view.add_argument("action", help="the action's name, e.g. lift")
    view.add_argument("--scene", type=int, default=None, help="only this sample scene")
    view.add_argument("--params", default="params.yaml", help="the params file (for paths)")
    view.add_argument("--rerun-dir", default=None, help="override paths.rerun")
    view.add_argument("--print-command", action="store_true",
                      help="print the viewer command instead of running it")
    view.add_argument("--save", metavar="FILE.rrd", default=None,
                      help="merge every layer (and the layout) into one .rrd instead of opening it")
    view.set_defaults(func=_view)
    return parser


def main(argv: list[str] | None = None) -> None:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except MeansendError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
