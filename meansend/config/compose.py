"""Compose `conf/` into `params.yaml` exactly as `dvc exp run` does (DVC's Hydra composition)."""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from meansend.errors import ConfigError


def compose_params(conf_dir: str | Path = "conf", overrides: list[str] | None = None,
                   plugins_path: str | Path = ".") -> str:
    """The YAML text of the composed config; a composition error is a one-line ConfigError."""
    from hydra import compose, initialize_config_dir
    from hydra.core.plugins import Plugins
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    conf_dir = Path(conf_dir).resolve()
    if not (conf_dir / "config.yaml").is_file():
        raise ConfigError(f"{conf_dir / 'config.yaml'}: no such file")
    # As dvc.utils.hydra.load_hydra_plugins: the repo root holds the `hydra_plugins` package.
    sys.path.append(str(Path(plugins_path).resolve()))
    try:
        Plugins.instance()
    finally:
        sys.path.pop()
    try:
        with initialize_config_dir(str(conf_dir), version_base=None):
            cfg = compose(config_name="config", overrides=list(overrides or []))
        OmegaConf.resolve(cfg)
    except (HydraException, OmegaConfBaseException) as exc:
        checked = _config_error(exc)
        if checked is not None:  # the schema's own check (hydra_schema.checked), as it said it
            raise ConfigError(str(checked)) from None
        raise ConfigError(one_line(exc)) from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:  # Hydra lets these through
        raise ConfigError(_unreadable_file(conf_dir) or one_line(exc)) from None
    except ValueError as exc:  # Hydra's own check of an override's shape, e.g. `=1`
        raise ConfigError(f"overrides {' '.join(overrides or [])}: {one_line(exc)}") from None
    return OmegaConf.to_yaml(cfg)


def _unreadable_file(conf_dir: Path) -> str | None:
    """The one line naming the first file under `conf_dir` (hidden ones, an editor's lock or
    swap files, left out, as Hydra does) that OmegaConf's YAML loader refuses, if any."""
    from omegaconf._utils import get_yaml_loader  # OmegaConf's: duplicate keys are errors

    for path in sorted(conf_dir.rglob("*.yaml")):
        if any(part.startswith(".") for part in path.relative_to(conf_dir).parts):
            continue
        try:
            yaml.load(path.read_text(encoding="utf-8"), Loader=get_yaml_loader())
        except UnicodeDecodeError as exc:
            return f"{path}: not UTF-8 text (byte {exc.start})"
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            problem = getattr(exc, "problem", None)
            return (f"{path}: not valid YAML" + (f" at line {mark.line + 1}" if mark else "")
                    + (f" ({problem})" if problem else ""))
        except OSError as exc:
            return f"{path}: cannot read ({exc.strerror or exc})"
    return None


def key_diff(ours: Any, theirs: Any, names: tuple[str, str], key: str = "") -> list[str]:
    """One line per dotted key whose value differs between two plain trees (or that one lacks)."""
    if isinstance(ours, Mapping) and isinstance(theirs, Mapping):
        out = []
        for name in [*ours, *(k for k in theirs if k not in ours)]:
            full = f"{key}.{name}" if key else str(name)
            if name not in theirs:
                out.append(f"{full}: not in {names[1]}")
            elif name not in ours:
                out.append(f"{full}: missing from {names[0]}")
            else:
                out.extend(key_diff(ours[name], theirs[name], names, full))
        return out
    if ours == theirs and type(ours) is type(theirs):
        return []
    return [f"{key}: {ours!r} in {names[0]}, {theirs!r} in {names[1]}"]


def _config_error(exc: BaseException) -> ConfigError | None:
    """The ConfigError that a resolver raised, somewhere in the chain OmegaConf wrapped it in."""
    seen = 0
    while exc is not None and seen < 10:
        if isinstance(exc, ConfigError):
            return exc
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def one_line(exc: BaseException) -> str:
    """Hydra's and OmegaConf's multi-line messages, folded to one line that names the key."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    key = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("full_key:")), "")
    head = lines[0] if lines else type(exc).__name__
    cause = exc.__cause__
    if cause is not None and str(cause).strip():
        head = f"{head}: {str(cause).strip().splitlines()[0]}"
    return f"{key}: {head}" if key and key not in head else head
