"""Registers the params schema with Hydra's ConfigStore, for `dvc exp run` and `meansend params`.

Hydra discovers `hydra_plugins.meansend_schemas` (DVC puts the repo root on the plugin path)
and calls `register_schemas` before it composes `conf/`, so that a wrong type or an unknown
key fails composition with the key named. Ranges are checked later, by `load_params`.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from meansend.config.action import ACTION_SCHEMAS
from meansend.config.root import Config


def hydra_root_schema() -> type:
    """The root dataclass as OmegaConf takes it: actions typed per file, not per mapping."""
    hints = typing.get_type_hints(Config)
    fields = []
    for f in dataclasses.fields(Config):
        if f.name == "actions":
            fields.append(("actions", dict[str, Any], dataclasses.field(default_factory=dict)))
        elif f.default_factory is not dataclasses.MISSING:
            fields.append((f.name, hints[f.name], dataclasses.field(default_factory=f.default_factory)))
        else:
            fields.append((f.name, hints[f.name], dataclasses.field(default=f.default)))
    return dataclasses.make_dataclass("MeansendSchema", fields, namespace={"__module__": __name__})


def register_schemas() -> None:
    """Store the root schema as `meansend_schema`, each action's as `action/<program>_schema`."""
    from hydra.core.config_store import ConfigStore

    store = ConfigStore.instance()
    store.store(name="meansend_schema", node=hydra_root_schema())
    for program, schema in ACTION_SCHEMAS.items():
        store.store(group="action", name=f"{program}_schema", node=schema)
