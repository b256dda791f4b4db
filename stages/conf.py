"""Stage `conf`: params.yaml was composed from conf/ as it is now.

DVC reads params.yaml, never conf/, so after an edit of conf/ that `meansend params` did not
follow, no stage's params change and `dvc status` would call the pipeline up to date. This
stage lists conf/ as a dep (and `conf_digest` as its param): `dvc status` names it after such
an edit, and `dvc repro` runs it, where `load_params` refuses the params file in one line
(`meansend.config.digest.check_composed`) before any other stage uses the old values. It
runs again only when conf/, the digest params.yaml records or its code changes. Its output is
a mark whose bytes never change: every simulate stage depends on it, so that a targeted
`dvc repro <stage>` runs the check first (and stops there), while a new digest reruns nothing
below it.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from meansend.artifacts import write_text
from meansend.config import load_params
from meansend.config.digest import conf_digest
from meansend.errors import ConfigError
from meansend.stage import run_stage, stage_parser

log = logging.getLogger("conf")

MARK = "params.yaml was composed from conf/ as it is now\n"  # the same bytes every time


def main(args: argparse.Namespace) -> None:
    conf = Path(args.params).parent / "conf"
    if not (conf / "config.yaml").is_file():
        raise ConfigError(f"{conf}/config.yaml: no such file (params.yaml is composed from conf/)")
    cfg = load_params(args.params)  # refuses a params file composed from another conf/
    write_text(args.out, MARK)
    log.info("%s: composed from %s/ as it is now (profile %s, digest %s)", args.params, conf,
             cfg.profile, conf_digest(conf))


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__.splitlines()[0], action=False)
    p.add_argument("--out", required=True, help="reports/conf/checked.txt (a mark, always the same)")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
