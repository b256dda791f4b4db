"""The `meansend` command: compose params, check them, open recordings in the Rerun viewer,
predict on a novel scene, export a pipeline scene as files."""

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
    from meansend.learning.estimators import check_estimator

    check_estimator(composed["train"]["estimator"])  # scikit-learn checks settings when fitting
    out = Path(args.out)
    if args.check:
        if not out.is_file():
            what = "a folder, not a file" if out.is_dir() else "no such file"
            raise MeansendError(f"{out}: {what} (run `meansend params`)")
        try:
            current = yaml.safe_load(out.read_text(encoding="utf-8"))
        except (yaml.YAMLError, UnicodeDecodeError):
            raise MeansendError(f"{out}: not valid YAML (run `meansend params`)") from None
        if not isinstance(current, dict):
            raise MeansendError(f"{out}: expected a mapping of params sections (run "
                                "`meansend params`)")
        differ = key_diff(current, composed, (str(out), f"{args.conf}/"))
        differ.sort(key=lambda line: line.startswith("conf_digest:"))  # the values first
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


def _scene(args: argparse.Namespace, cfg):
    """The scene of the predict flags: two cloud files or an RGB-D capture."""
    from meansend.predict import scene_from_capture, scene_from_clouds

    radius = cfg.simulate.workspace_radius
    if args.depth or args.colour:
        for flag in ("depth", "colour", "camera"):
            if not getattr(args, flag):
                raise MeansendError(f"--{flag}: an RGB-D capture needs --depth, --colour and "
                                    "--camera")
        if args.toy or args.other:
            raise MeansendError("--toy/--other: give either two clouds or an RGB-D capture")
        if args.pose:
            raise MeansendError("--pose: only for two clouds (a capture's pose is in its "
                                "--camera file)")
        return scene_from_capture(args.depth, args.colour, args.camera, segment=cfg.segment,
                                  workspace_radius=radius,
                                  colours={"toy": args.toy_colour, "other": args.other_colour})
    for role in ("toy", "other"):
        if not getattr(args, role):
            raise MeansendError(f"--{role}: give the {role}'s point cloud (or an RGB-D capture: "
                                "--depth, --colour, --camera)")
    for flag, why in (("camera", "for clouds in a camera's frame, give its file as --pose"),
                      ("toy_colour", "a cloud file is one object already"),
                      ("other_colour", "a cloud file is one object already")):
        if getattr(args, flag):
            raise MeansendError(f"--{flag.replace('_', '-')}: only with an RGB-D capture "
                                f"(--depth, --colour; {why})")
    return scene_from_clouds(args.toy, args.other, pose=args.pose, workspace_radius=radius,
                             min_points=cfg.segment.min_points)


def _predict(args: argparse.Namespace) -> None:
    import json

    from meansend.config import load_params
    from meansend.predict import check_actions, predict_scene, trained_otherwise, unfitted_actions

    cfg = load_params(args.params)
    actions = check_actions(args.action, list(cfg.actions))
    models = args.models or cfg.paths.models
    if not args.action:
        # every action by default: one that `train` could fit nothing for (in no space) is
        # left out, with its reason (named with --action, it is an error)
        unfitted = unfitted_actions(models, actions)
        for action, reason in unfitted.items():
            print(f"note: {action}: no model to predict with ({reason}), left out", file=sys.stderr)
        actions = [a for a in actions if a not in unfitted]
        if not actions:
            raise MeansendError(f"{models}: no action has a model to predict with (see the "
                                "notes above)")
    scene = _scene(args, cfg)
    predictions = predict_scene(scene.clouds["other"], scene.clouds["toy"], models=models,
                                actions=actions, space=args.space)
    for action, found in trained_otherwise(predictions, cfg).items():
        if found is None:
            what = "its card records no params hash (which params trained it is unknown)"
        else:  # the hint only for this repository's models folder
            hint = "; `dvc repro` makes this one's" if models == cfg.paths.models else ""
            what = f"trained with other params than {args.params}'s (stale, or made elsewhere{hint})"
        print(f"note: {action}: {Path(models) / action}: {what}; predicted with it as trained",
              file=sys.stderr)
    if args.rerun:
        from meansend.recording.novel import log_novel_scene

        log_novel_scene(args.rerun, scene.clouds, predictions, scene.capture)
    if args.json:
        print(json.dumps({a: {"space": p.space, "probability": p.probability}
                          for a, p in predictions.items()}, indent=2))
        return
    print(f"{'action':<12} {'space':<8} P(success)")
    for action, p in predictions.items():
        print(f"{action:<12} {p.space:<8} {p.probability:.3f}{'' if p.default else ' (forced)'}")


def _export(args: argparse.Namespace) -> None:
    from meansend.config import load_params
    from meansend.export import export_scene

    if not args.out.strip():
        raise MeansendError("--out: give the folder to write (an empty path)")
    cfg = load_params(args.params)
    cfg.action(args.action)
    paths = cfg.paths
    written = export_scene(
        args.scene, args.out, trials=f"{paths.simulate}/{args.action}/trials.parquet",
        frames=f"{paths.render}/{args.action}/frames.parquet",
        points=f"{paths.segment}/{args.action}/points.parquet", action=args.action, cfg=cfg)
    print(f"wrote {len(written)} files to {args.out}: " + ", ".join(p.name for p in written))


def _scene_id(text: str) -> int:
    """A scene id flag: an integer from 0 up to the largest Parquet's int64 holds."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a scene id (an integer), got {text!r}") from None
    if not 0 <= value < 2**63:
        raise argparse.ArgumentTypeError(f"expected a scene id from 0, got {value}")
    return value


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
    view.add_argument("--scene", type=_scene_id, default=None, help="only this sample scene")
    view.add_argument("--params", default="params.yaml", help="the params file (for paths)")
    view.add_argument("--rerun-dir", default=None, help="override paths.rerun")
    view.add_argument("--print-command", action="store_true",
                      help="print the viewer command instead of running it")
    view.add_argument("--save", metavar="FILE.rrd", default=None,
                      help="merge every layer (and the layout) into one .rrd instead of opening it")
    view.set_defaults(func=_view)

    predict = sub.add_parser(
        "predict", help="P(success) of each action in a novel scene (two clouds or an RGB-D capture)")
    clouds = predict.add_argument_group("two point clouds (PLY, PCD or .npy; metres)")
    clouds.add_argument("--toy", metavar="FILE", help="object B, the toy")
    clouds.add_argument("--other", metavar="FILE", help="object A (the base, obstacle or rake)")
    clouds.add_argument("--pose", metavar="CAMERA.yaml",
                        help="the clouds are in this camera's optical frame (default: robot frame)")
    capture = predict.add_argument_group("or an RGB-D capture")
    capture.add_argument("--depth", metavar="FILE", help="16-bit PNG in mm, or .npy in metres")
    capture.add_argument("--colour", metavar="FILE.png", help="the colour image (RGB)")
    capture.add_argument("--camera", metavar="CAMERA.yaml", help="intrinsics, pose (and colours)")
    capture.add_argument("--toy-colour", metavar="R,G,B", help="the toy's colour (0..255 each)")
    capture.add_argument("--other-colour", metavar="R,G,B", help="object A's colour")
    predict.add_argument("--action", action="append", metavar="A",
                         help="only this action (repeatable; default: all)")
    predict.add_argument("--space", help="force this state space (default: each action's best)")
    predict.add_argument("--models", default=None, help="the models folder (default: paths.models)")
    predict.add_argument("--params", default="params.yaml",
                         help="the params file (paths, segment, workspace)")
    predict.add_argument("--json", action="store_true",
                         help='print {action: {"space": s, "probability": p}}')
    predict.add_argument("--rerun", metavar="OUT.rrd", help="also save the clouds and predictions")
    predict.set_defaults(func=_predict)

    export = sub.add_parser("export", help="write a pipeline scene as PLY, PCD and an RGB-D capture")
    export.add_argument("action", help="the action's name, e.g. lift")
    export.add_argument("--scene", type=_scene_id, required=True, help="the scene id")
    export.add_argument("--out", required=True, help="the folder to write")
    export.add_argument("--params", default="params.yaml", help="the params file (for paths)")
    export.set_defaults(func=_export)
    return parser


def main(argv: list[str] | None = None) -> None:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except MeansendError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
