"""Range checks for config dataclasses' `__post_init__`; keys are relative to the section."""

from meansend.errors import ConfigError


def require(condition: bool, key: str, message: str) -> None:
    """Raise ConfigError('<key>: <message>') unless `condition` holds."""
    if not condition:
        raise ConfigError(f"{key}: {message}")


def positive(value: float, key: str) -> None:
    require(value > 0, key, f"must be > 0, got {value!r}")


def non_negative(value: float, key: str) -> None:
    require(value >= 0, key, f"must be >= 0, got {value!r}")


def fraction(value: float, key: str) -> None:
    require(0.0 <= value <= 1.0, key, f"must be in [0, 1], got {value!r}")
