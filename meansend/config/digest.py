"""Which `conf/` a params file was composed from: the digest of conf/'s content.

Composition (`meansend params`, or DVC's own for `dvc exp run`) fills `conf_digest` in
through the `meansend_conf_digest` resolver, which the Hydra plugin registers with the
digest of the config directory being composed. Every stage checks (`load_params`, before it
reads anything else) that a params file with a `conf/` beside it holds that conf/'s digest
(`check_composed`): after an edit of conf/ that `meansend params` did not follow, a stage
that runs (forced, or for another change) would otherwise use the old values. DVC reads
params.yaml, not conf/: the stage `conf` (stages/conf.py), whose dep is conf/, makes `dvc
status` name such an edit and `dvc repro` fail on it; `make repro` checks the whole file
first. The digest is of the parsed YAML of every file and of Hydra's `# @` directives, so
other comments and the layout do not count; overrides (`dvc exp run -S`) do not enter it, so
an experiment's params.yaml passes.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import yaml

from meansend.errors import ConfigError

RESOLVER = "meansend_conf_digest"
# libyaml's safe loader where PyYAML was built with it: 2 ms against 34 ms for params.yaml,
# which every stage and every `meansend` command reads (`load_params`)
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def conf_digest(conf_dir: str | Path) -> str:
    """16 hex digits of sha256 over every YAML file under `conf_dir` (hidden ones, an
    editor's lock or swap files, left out): its path and content."""
    conf_dir = Path(conf_dir)
    digest = hashlib.sha256()
    for path in sorted(conf_dir.rglob("*.yaml")):
        if any(part.startswith(".") for part in path.relative_to(conf_dir).parts):
            continue
        try:
            text = path.read_text(encoding="utf-8")
            # Hydra's directives (`# @package ...`) are comments to YAML but change composition
            directives = [line for line in text.splitlines() if line.startswith("# @")]
            content = json.dumps([directives, yaml.load(text, Loader=SAFE_LOADER)], sort_keys=True,
                                 default=str)
        except (UnicodeDecodeError, yaml.YAMLError, TypeError):  # composition says what is wrong
            content = path.read_bytes().hex()
        except OSError as exc:  # unreadable (composition would say so): its reason counts
            content = f"unreadable: {exc.strerror}"
        digest.update(path.relative_to(conf_dir).as_posix().encode() + b"\0")
        digest.update(content.encode() + b"\0")
    return digest.hexdigest()[:16]


def check_composed(params: str | Path, recorded: str, profile: str = "default") -> None:
    """A ConfigError unless `params` (whose `conf_digest` is `recorded`, of profile `profile`)
    was composed from the `conf/` beside it, as it is now; a params file with no conf/ beside
    it is not checked (nor one composed from another config directory: docs/CONTRACTS.md)."""
    conf = Path(params).parent / "conf"
    if not (conf / "config.yaml").is_file():
        return
    if recorded != conf_digest(conf):
        command = "meansend params" + ("" if profile == "default" else f" profile={profile}")
        raise ConfigError(f"{params}: not composed from {conf}/ as it is now (edited since?): "
                          f"run `{command}` (and an experiment's other -S overrides) to compose "
                          "it again")
