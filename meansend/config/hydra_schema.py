"""Registers the params schema with Hydra's ConfigStore, for `dvc exp run` and `meansend params`.

Hydra discovers `hydra_plugins.meansend_schemas` (DVC puts the repo root on the plugin path)
and calls `register_schemas` before it composes `conf/`, so that a wrong type or an unknown
key fails composition with the key named.

The schemas Hydra sees mirror the config dataclasses with every default removed (`???`), so
that every value of params.yaml comes from `conf/`: a key that conf/ leaves out is missing,
not filled in from code. The profile files set `profile` through the `meansend_checked`
resolver, which validates the whole composed tree (`to_dataclass`: types, ranges, every key
present) when Hydra's caller resolves it; DVC resolves before it writes params.yaml, so
`dvc exp run -S actions.lift.lift_height=-1` fails there, with params.yaml and every output
as they were.
"""

from __future__ import annotations

import dataclasses
import functools
import typing
from typing import Any

from meansend.config.action import ACTION_SCHEMAS
from meansend.config.root import Config
from meansend.errors import ConfigError

RESOLVER = "meansend_checked"


@functools.cache
def without_defaults(cls: type) -> type:
    """`cls` as a dataclass of the same fields and types, each without a default (`???`)."""
    from omegaconf import MISSING

    hints = typing.get_type_hints(cls)
    fields = []
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        if cls is Config and f.name == "actions":
            # typed per file (conf/action/<name>.yaml names its schema), not per mapping
            fields.append((f.name, dict[str, Any], dataclasses.field(default_factory=dict)))
            continue
        if dataclasses.is_dataclass(hint):
            hint = without_defaults(hint)
        fields.append((f.name, hint, dataclasses.field(default=MISSING)))
    return dataclasses.make_dataclass(f"{cls.__name__}Schema", fields,
                                      namespace={"__module__": __name__})


def checked(value: str, *, _root_: Any) -> str:
    """The `meansend_checked` resolver: `value`, once the whole composed tree validates."""
    from omegaconf import OmegaConf

    from meansend.config import to_dataclass

    data = OmegaConf.to_container(_root_, resolve=False)
    data["profile"] = value  # this very node, still an interpolation in `data`
    tree = OmegaConf.create(data)
    missing = sorted(OmegaConf.missing_keys(tree))
    if missing:
        raise ConfigError(f"{missing[0]}: missing from conf/ (every key needs its value there)")
    OmegaConf.resolve(tree)  # any other interpolation conf/ holds
    to_dataclass(Config, OmegaConf.to_container(tree), "", complete=True)
    return value


def register_schemas(conf_dir: str | None = None) -> None:
    """Store the root schema as `meansend_schema`, each action's as `action/<program>_schema`,
    and register the validating resolver and the one that gives `conf_dir`'s digest."""
    from hydra.core.config_store import ConfigStore
    from omegaconf import OmegaConf

    from meansend.config.digest import RESOLVER as DIGEST
    from meansend.config.digest import conf_digest

    digest = conf_digest(conf_dir) if conf_dir else ""
    OmegaConf.register_new_resolver(DIGEST, lambda: digest, replace=True)

    store = ConfigStore.instance()
    store.store(name="meansend_schema", node=without_defaults(Config))
    for program, schema in ACTION_SCHEMAS.items():
        store.store(group="action", name=f"{program}_schema", node=without_defaults(schema))
    OmegaConf.register_new_resolver(RESOLVER, checked, replace=True)
