"""Compose `conf/` into `params.yaml` exactly as `dvc exp run` does (DVC's Hydra composition)."""

from __future__ import annotations

import sys
from pathlib import Path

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
        raise ConfigError(one_line(exc)) from None
    return OmegaConf.to_yaml(cfg)


def one_line(exc: BaseException) -> str:
    """Hydra's and OmegaConf's multi-line messages, folded to one line that names the key."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    key = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("full_key:")), "")
    head = lines[0] if lines else type(exc).__name__
    cause = exc.__cause__
    if cause is not None and str(cause).strip():
        head = f"{head}: {str(cause).strip().splitlines()[0]}"
    return f"{key}: {head}" if key and key not in head else head
