"""The figures: learning curves like the paper's Fig. 6, relations like its Fig. 7, and
beyond the paper a reliability diagram and the seen/unseen-object accuracy gap.

Every space keeps one style in every figure: the paper's extended spaces (PCA + histogram)
solid, the histogram-only spaces dashed in the same colour, PCA grey, the two baselines
black (distance dotted, the relation oracle dash-dotted).
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from meansend.artifacts import atomic_path
from meansend.learning.evaluate import CurvePoint
from meansend.learning.spaces import RELATIONS

COLOURS = {"pca": "#7f7f7f", "1d": "#1f77b4", "2d": "#d62728", "3d": "#2ca02c",
           "hist1d": "#1f77b4", "hist2d": "#d62728", "hist3d": "#2ca02c",
           "distance": "#000000", "relation": "#8c564b"}
LINESTYLES = {"hist1d": "--", "hist2d": "--", "hist3d": "--", "distance": ":",
              "relation": "-."}
LABELS = {"1d": "1d (PCA + 1D hist.)", "2d": "2d (PCA + 2D hist.)", "3d": "3d (PCA + 3D hist.)",
          "hist1d": "hist1d (1D hist. only)", "hist2d": "hist2d (2D hist. only)",
          "hist3d": "hist3d (3D hist. only)", "distance": "distance (centroid distance)",
          "relation": "relation (oracle label)"}
DPI = 150
# Nine calibration lines in one panel cannot be told apart: the diagram draws the paper's
# spaces and the distance baseline; metrics.json has every space's ECE and Brier score.
RELIABILITY_SPACES = ("pca", "1d", "2d", "3d", "distance")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # no display on a build machine
    import matplotlib.pyplot as plt

    return plt


def _point_and_interval(ax, x: float, value: float, interval: tuple[float, float] | None,
                        **style) -> None:
    """`value` at `x` with a bar over `interval` (low, high), in matplotlib's error-bar style.

    A percentile bootstrap interval need not hold the value it is drawn with (a narrow
    `evaluate.ci`, a skewed resampling), and error bars, measured from the value, cannot
    reach past it: such an interval is drawn about its own middle, the value as a point."""
    if interval is None or interval[0] <= value <= interval[1]:
        err = None if interval is None else [[value - interval[0]], [interval[1] - value]]
        ax.errorbar(x, value, yerr=err, **style)
        return
    low, high = interval
    bar = {k: v for k, v in style.items() if k not in ("fmt", "label", "markerfacecolor",
                                                       "markersize")}
    ax.errorbar(x, (low + high) / 2, yerr=(high - low) / 2, **{**bar, "fmt": "none"})
    ax.errorbar(x, value, **style)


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
    fig, axes = _action_grid(plt, len(actions), (4.3, 3.3), sharey=True)
    for ax, action in zip(axes.flat, actions, strict=False):
        drawn = False
        for i, (space, points) in enumerate(curves[action].items()):
            if not points:
                continue
            n = np.array([p.n_train for p in points])
            mean = np.array([p.accuracy for p in points])
            colour = COLOURS.get(space)
            ax.plot(n, mean, marker="o", markersize=2.5, color=colour,
                    linestyle=LINESTYLES.get(space, "-"), linewidth=1.2,
                    label=LABELS.get(space, space))
            last = points[-1]
            if math.isfinite(last.low):
                # nine overlapping bands read as one grey smear: the interval is drawn at
                # the largest size only, each space's bar a little to the right of the last
                _point_and_interval(ax, last.n_train * 1.04 ** (i + 1), last.accuracy,
                                    (last.low, last.high), color=colour, linewidth=0.9,
                                    capsize=1.5, fmt="o", markersize=2)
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
    for ax in axes[-1]:
        ax.set_xlabel("training scenes (log)")
    for ax in axes[:, 0]:
        ax.set_ylabel("test accuracy")
    _legend_on_top(fig, axes, f"state space: mean test accuracy over repeats and scenes; bars at "
                              f"the right: its {level:.0%} bootstrap interval over both at the "
                              "largest size")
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


def _action_grid(plt, panels: int, size: tuple[float, float], **share: bool):
    """(figure, (rows, 3) axes) with one panel (`size` inches) per action, row by row; the
    panels beyond `panels` hidden."""
    columns = 3
    rows = max(1, math.ceil(panels / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(size[0] * columns, size[1] * rows),
                             squeeze=False, **share)
    for ax in axes.flat[panels:]:
        ax.set_visible(False)
    return fig, axes


def _legend_on_top(fig, axes, title: str) -> None:
    handles, labels = [], []
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    ncol = min(len(labels), 5) or 1
    fig.legend(handles, labels, loc="upper center", ncol=ncol, frameon=False, fontsize=8,
               title=title, title_fontsize=9)
    top = (0.45 + 0.22 * math.ceil(len(labels) / ncol)) / fig.get_figheight()
    fig.tight_layout(rect=(0, 0, 1, 1 - top))


def reliability_figure(bins: dict[str, dict[str, tuple]], path: str | Path) -> None:
    """One panel per action: observed success rate against mean predicted probability per
    bin (`metrics.calibration_bins` of the largest size's fits, pooled over repeats), per
    space; the diagonal is perfect calibration. Bins with fewer than 5 scenes are not drawn."""
    plt = _pyplot()
    actions = list(bins)
    fig, axes = _action_grid(plt, len(actions), (4.0, 3.3), sharex=True, sharey=True)
    for ax, action in zip(axes.flat, actions, strict=False):
        ax.plot([0, 1], [0, 1], color="black", linewidth=0.6, linestyle=":")
        for space, value in bins[action].items():
            if value is None or space not in RELIABILITY_SPACES:
                continue
            count, mean, rate = value
            shown = count >= 5
            ax.plot(mean[shown], rate[shown], marker="o", markersize=2.5, linewidth=1.0,
                    color=COLOURS.get(space), linestyle=LINESTYLES.get(space, "-"),
                    label=LABELS.get(space, space))
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_title(action)
        ax.grid(True, alpha=0.25)
    for ax in axes[-1]:
        ax.set_xlabel("mean predicted P(success) in the bin")
    for ax in axes[:, 0]:
        ax.set_ylabel("observed success rate")
    _legend_on_top(fig, axes, "reliability of the largest training size's fits on the test "
                              "scenes (pooled over repeats; dotted: perfect calibration)")
    _save(fig, path)
    plt.close(fig)


def unseen_figure(seen: dict[str, dict[str, dict]], unseen: dict[str, dict[str, dict]],
                  path: str | Path, level: float) -> None:
    """One panel per action: per space, the final accuracy on the seen-object test scenes
    (filled) and on the unseen-object scenes (open), each with its interval."""
    plt = _pyplot()
    actions = list(seen)
    fig, axes = _action_grid(plt, len(actions), (4.4, 3.2), sharey=True)
    for ax, action in zip(axes.flat, actions, strict=False):
        spaces = list(seen[action])
        for i, space in enumerate(spaces):
            colour = COLOURS.get(space)
            for offset, source, face, label in ((-0.15, seen, colour, "seen objects"),
                                                (0.15, unseen, "white", "unseen objects")):
                m = source.get(action, {}).get(space)
                if not m or not math.isfinite(m["accuracy"]):
                    continue
                low, high = m["accuracy_ci95"]
                _point_and_interval(ax, i + offset, m["accuracy"],
                                    (low, high) if math.isfinite(low) else None, fmt="o",
                                    color=colour, markerfacecolor=face, markersize=4, capsize=2,
                                    linewidth=1, label=label if i == 0 else None)
        ax.axhline(0.5, color="black", linewidth=0.6, linestyle=":")
        ax.set_xticks(range(len(spaces)), spaces, rotation=60, fontsize=7)
        ax.set_ylim(0.0, 1.02)
        n_seen = next((m["n_test"] for m in seen[action].values() if m), 0)
        n_unseen = next((m["n_test"] for m in unseen.get(action, {}).values() if m), 0)
        ax.set_title(f"{action} (test {n_seen}, unseen {n_unseen})", fontsize=9)
        ax.grid(True, axis="y", alpha=0.25)
    for ax in axes[:, 0]:
        ax.set_ylabel("accuracy, largest size")
    _legend_on_top(fig, axes, f"filled: test scenes of seen objects; open: scenes with an "
                              f"unseen object ({level:.0%} bootstrap intervals)")
    _save(fig, path)
    plt.close(fig)
