"""The two figures: learning curves like the paper's Fig. 6, relations like its Fig. 7."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from meansend.artifacts import atomic_path
from meansend.learning.evaluate import CurvePoint
from meansend.learning.spaces import RELATIONS

COLOURS = {"pca": "#7f7f7f", "1d": "#1f77b4", "2d": "#d62728", "3d": "#2ca02c"}
DPI = 150


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # no display on a build machine
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | Path) -> None:
    buffer = io.BytesIO()
    # no timestamps or software tags in the PNG, so equal inputs give equal bytes
    fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": None})
    with atomic_path(path) as tmp:
        tmp.write_bytes(buffer.getvalue())


def learning_curves_figure(curves: dict[str, dict[str, list[CurvePoint]]], path: str | Path,
                           level: float) -> None:
    """One panel per action (3 columns), log x: mean test accuracy and its band per space."""
    plt = _pyplot()
    from matplotlib import ticker

    actions = list(curves)
    columns = 3
    rows = max(1, math.ceil(len(actions) / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(4.0 * columns, 3.0 * rows), squeeze=False,
                             sharey=True)
    for ax, action in zip(axes.flat, actions, strict=False):
        drawn = False
        for space, points in curves[action].items():
            if not points:
                continue
            n = np.array([p.n_train for p in points])
            mean = np.array([p.accuracy for p in points])
            low, high = np.array([p.low for p in points]), np.array([p.high for p in points])
            colour = COLOURS.get(space)
            ax.plot(n, mean, marker="o", markersize=3, color=colour, label=space)
            if np.isfinite(low).any():
                ax.fill_between(n, low, high, color=colour, alpha=0.2, linewidth=0)
            drawn = True
        ax.axhline(0.5, color="black", linewidth=0.6, linestyle=":")
        ax.set_xscale("log")
        # plain numbers at 1-2-5 steps: training sizes read better than powers of ten
        ax.xaxis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(ticker.NullFormatter())
        ax.set_ylim(0.3, 1.02)
        ax.set_title(action)
        ax.grid(True, which="both", alpha=0.25)
        if not drawn:
            ax.text(0.5, 0.5, "no curve\n(too few balanced scenes)", ha="center", va="center",
                    transform=ax.transAxes, color="grey")
    for ax in axes.flat[len(actions):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("training scenes (log)")
    for ax in axes[:, 0]:
        ax.set_ylabel("test accuracy")
    handles, labels = [], []
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    fig.legend(handles, labels, loc="upper center", ncol=max(1, len(labels)), frameon=False,
               title=f"state space (mean over repeats, {level:.0%} interval)")
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.75 / fig.get_figheight()))  # 0.75 in for the legend
    _save(fig, path)
    plt.close(fig)


def relations_figure(phi: dict[str, dict[str, float]], path: str | Path, space: str) -> None:
    """Heat map: actions (rows) by relations (columns) of phi in [-1, 1]; null drawn grey."""
    plt = _pyplot()
    actions = list(phi)
    values = np.array([[phi[a][r] if phi[a][r] is not None else np.nan for r in RELATIONS]
                       for a in actions], dtype=np.float64).reshape(len(actions), len(RELATIONS))
    fig, ax = plt.subplots(figsize=(5.5, 0.45 * max(len(actions), 1) + 1.6))
    cmap = plt.get_cmap("RdBu_r").with_extremes(bad="#dddddd")
    image = ax.imshow(np.ma.masked_invalid(values), cmap=cmap, vmin=-1, vmax=1, aspect="auto")
    for (i, j), v in np.ndenumerate(values):
        ax.text(j, i, "n/a" if np.isnan(v) else f"{v:+.2f}", ha="center", va="center",
                fontsize=8, color="white" if np.isfinite(v) and abs(v) > 0.6 else "black")
    ax.set_xticks(range(len(RELATIONS)), RELATIONS)
    ax.set_yticks(range(len(actions)), actions)
    ax.set_title(f"phi(predicted success, relation), {space} space, test scenes", fontsize=9)
    ax.set_xlabel("n/a: undefined (relation absent from the test scenes, or constant prediction)",
                  fontsize=7)
    fig.colorbar(image, ax=ax, label="phi")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
