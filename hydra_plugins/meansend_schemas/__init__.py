"""Hydra plugin: registers meansend's params schema before `conf/` is composed."""

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class MeansendSchemaPlugin(SearchPathPlugin):
    """Hydra calls this before every composition; the schema is registered then, not at import."""

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        from meansend.config.hydra_schema import register_schemas

        # the primary config directory (`conf/`), whose digest composition records
        main = [e.path for e in search_path.get_path() if e.provider == "main"]
        register_schemas(main[0].removeprefix("file://") if main else None)
