"""The validated params tree: `params.yaml` (composed from `conf/`) as typed dataclasses.

`load_params` is what every stage calls. `to_dataclass` turns a plain mapping into a
dataclass, checking unknown keys and types, and running each class's `__post_init__`
range checks; every problem is a `ConfigError` naming the full key. params.yaml must hold
every key (`complete`): a key left out is an error, never filled from a dataclass default.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from meansend.config.digest import SAFE_LOADER, check_composed
from meansend.config.root import Config
from meansend.errors import ConfigError

__all__ = ["Config", "ConfigError", "load_params", "to_dataclass", "section_hash_input",
           "stamp_params"]

# The params sections each stage stamps its tables with (their hash, `meansend.params_hash`),
# so that a reader of its output can check the file was made with params.yaml's values. Each
# stage's sections include those of every stage upstream of it: a table is refused if anything
# that made it differs from params.yaml, its inputs' params too (points segmented from frames of
# another seed or other render params, say, which pass a check of segment's own section).
_SIMULATE = ("seed", "simulate", "actions.{action}")
_RENDER = (*_SIMULATE, "render")
_SEGMENT = (*_RENDER, "segment")
_FEATURIZE = (*_SEGMENT, "featurize")
_BALANCE = (*_FEATURIZE, "balance")
STAMPED: dict[str, tuple[str, ...]] = {
    "simulate": _SIMULATE,
    "render": _RENDER,
    "segment": _SEGMENT,
    "featurize": _FEATURIZE,
    "balance": _BALANCE,
    "train": (*_BALANCE, "train"),
}


def load_params(path: str | Path = "params.yaml") -> Config:
    """Read and validate `params.yaml`; a missing, unparsable or invalid file is a ConfigError,
    and so is one with a `conf/` beside it that it was not composed from (`check_composed`)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such params file (run `meansend params` to compose conf/)")
    try:
        raw = yaml.load(path.read_text(encoding="utf-8"), Loader=SAFE_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: not valid YAML{where}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{path}: expected a mapping of params sections")
    cfg = to_dataclass(Config, raw, "", complete=True)
    check_composed(path, cfg.conf_digest, cfg.profile)
    return cfg


def to_dataclass(cls: type, data: Any, key: str, *, complete: bool = False) -> Any:
    """Build dataclass `cls` from mapping `data` found at dotted `key`, validating as it goes.

    With `complete`, every field must be in `data` (at every depth); without it, a field
    left out takes its default (for tests and code that build one section).
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"{key or '<root>'}: expected a mapping, got {_show(data)}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"{_join(key, unknown[0])}: unknown key (known: {', '.join(fields)})")
    hints = typing.get_type_hints(cls)
    values = {}
    for name, field in fields.items():
        full = _join(key, name)
        if name in data:
            values[name] = _convert(hints[name], data[name], full, complete)
        elif complete or (field.default is dataclasses.MISSING
                          and field.default_factory is dataclasses.MISSING):
            raise ConfigError(f"{full}: missing key (run `meansend params` to compose conf/)")
    try:
        return cls(**values)
    except ConfigError as exc:
        message = str(exc)
        # __post_init__ checks name keys relative to their own section
        raise ConfigError(message if not key or message.startswith(key) else f"{key}.{message}") \
            from None


def _convert(hint: Any, value: Any, key: str, complete: bool) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if dataclasses.is_dataclass(hint):
        if hasattr(hint, "schema_for"):
            try:
                hint = hint.schema_for(value)
            except ConfigError as exc:
                raise ConfigError(f"{key}.{exc}") from None
        return to_dataclass(hint, value, key, complete=complete)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _convert(inner[0], value, key, complete)
    if origin is typing.Literal:
        if value not in args:
            raise ConfigError(f"{key}: {_show(value)} is not one of {', '.join(map(str, args))}")
        return value
    if origin in (list, tuple):
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{key}: expected a list, got {_show(value)}")
        item = args[0] if args else Any
        return [_convert(item, v, f"{key}[{i}]", complete) for i, v in enumerate(value)]
    if origin in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{key}: expected a mapping, got {_show(value)}")
        item = args[1] if len(args) == 2 else Any
        return {str(k): _convert(item, v, _join(key, str(k)), complete) for k, v in value.items()}
    if hint is Any:
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected true or false, got {_show(value)}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key}: expected an integer, got {_show(value)}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key}: expected a number, got {_show(value)}")
        if not math.isfinite(value):
            raise ConfigError(f"{key}: expected a finite number, got {_show(value)}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected a string, got {_show(value)}")
        return value
    raise TypeError(f"unsupported config type {hint!r} at {key}")


def section_hash_input(cfg: Config, *names: str) -> dict[str, Any]:
    """The plain-data view of the named sections (dotted names allowed), for artifact params hashes."""
    out: dict[str, Any] = {}
    for name in names:
        node: Any = cfg
        for part in name.split("."):
            node = node[part] if isinstance(node, Mapping) else getattr(node, part)
        out[name] = dataclasses.asdict(node) if dataclasses.is_dataclass(node) else node
    return out


def stamp_params(cfg: Config, stage: str, action: str) -> dict[str, Any]:
    """What `stage` hashes into its tables of `action` (STAMPED), for writers and readers alike."""
    return section_hash_input(cfg, *(name.format(action=action) for name in STAMPED[stage]))


def _join(key: str, name: str) -> str:
    return f"{key}.{name}" if key else name


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
