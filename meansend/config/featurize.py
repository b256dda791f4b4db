"""Schema of the `featurize` section: log scaling, histogram layouts, method (docs/SPEC.md section 7)."""

from __future__ import annotations

from dataclasses import dataclass

from meansend.config.checks import positive, require

METHODS = ("fast", "exact")


@dataclass
class FeaturizeConfig:
    d0: float = 0.01
    dmax: float = 2.0
    bins_1d: int = 50
    bins_2d: int = 15
    bins_3d: int = 10
    smooth_sigma: float = 1.0
    method: str = "fast"

    def __post_init__(self) -> None:
        positive(self.d0, "d0")
        require(self.dmax > self.d0, "dmax", "must be > d0")
        for name in ("bins_1d", "bins_2d", "bins_3d"):
            require(getattr(self, name) >= 2, name, "must be >= 2")
        require(self.smooth_sigma >= 0, "smooth_sigma", "must be >= 0")
        require(self.method in METHODS, "method",
                f"must be one of {', '.join(METHODS)}, got {self.method!r}")
