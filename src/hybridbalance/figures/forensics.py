"""Figures of the hypothesis search: the distance per family (a tornado chart) and the verdict of
every claim under every hypothesis. Both read only the search's tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from hybridbalance.figures.style import new_figure, save_figure

__all__ = ["plot_tornado", "plot_verdict_matrix", "VERDICT_CODES"]

VERDICT_CODES = {"reproduced": 3, "partly": 2, "not reproduced": 1, "not testable": 0, "not recomputed": -1}
_VERDICT_COLOURS = ["#dddddd", "#ffffff", "#d62728", "#ffbf00", "#2ca02c"]  # in code order -1..3


def plot_tornado(hyp: pd.DataFrame, pdf: str | Path, png: str | Path) -> None:
    """Per stage-one family, the range of ``distance_total`` over its levels (a bar from the least
    to the largest, each level a dot), against the default's (the vertical line); families sorted
    by how far their best level lowers the total."""
    total = pd.to_numeric(hyp["distance_total"], errors="coerce")
    hyp = hyp.assign(total=total)
    default = float(hyp.loc[hyp["hypothesis"] == "default", "total"].iloc[0])
    one = hyp[(hyp["stage"] == "one factor") & (hyp["hypothesis"] != "default")]
    fams = sorted(one["family"].unique(), key=lambda f: (one.loc[one["family"] == f, "total"].min(), f), reverse=True)
    fig, ax = new_figure(width=6.0, height=0.32 * len(fams) + 1.0)
    for i, f in enumerate(fams):
        sub = one[one["family"] == f]
        vals = np.append(sub["total"].to_numpy(float), default)
        ax.barh(i, np.nanmax(vals) - np.nanmin(vals), left=np.nanmin(vals), color="#9ecae1", height=0.6)
        ax.plot(sub["total"], [i] * len(sub), "k.", ms=4)
        best = sub.loc[sub["total"].idxmin()] if sub["total"].notna().any() else None
        if best is not None:
            ax.annotate(
                str(best["level"]),
                (best["total"], i),
                xytext=(-3, 0),
                textcoords="offset points",
                ha="right",
                va="center",
                fontsize=6,
            )
    ax.axvline(default, color="k", lw=0.8)
    ax.set_yticks(range(len(fams)), fams)
    ax.set_xlabel("distance to the paper, total (0 = every cell as printed)")
    ax.set_title("One factor at a time: distance per family (line: our default)", fontsize=8)
    save_figure(fig, pdf, png)


def plot_verdict_matrix(claims: pd.DataFrame, pdf: str | Path, png: str | Path) -> None:
    """Claim (rows) by hypothesis (columns), coloured by verdict."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    hyps = list(dict.fromkeys(claims["hypothesis"]))
    ids = sorted(claims["claim_id"].unique())
    grid = np.full((len(ids), len(hyps)), np.nan)
    for _, r in claims.iterrows():
        grid[ids.index(r["claim_id"]), hyps.index(r["hypothesis"])] = VERDICT_CODES[r["verdict"]]
    fig, ax = new_figure(width=max(4.0, 0.22 * len(hyps) + 1.5), height=0.22 * len(ids) + 2.6)
    cmap = ListedColormap(_VERDICT_COLOURS)
    ax.imshow(grid, cmap=cmap, norm=BoundaryNorm(np.arange(-1.5, 4.0), cmap.N), aspect="auto")
    ax.set_yticks(range(len(ids)), [f"claim {i}" for i in ids], fontsize=6)
    ax.set_xticks(range(len(hyps)), hyps, rotation=90, fontsize=5)
    ax.legend(
        handles=[Patch(facecolor=_VERDICT_COLOURS[c + 1], edgecolor="k", label=v) for v, c in VERDICT_CODES.items()],
        fontsize=5,
        loc="upper left",
        bbox_to_anchor=(1.0, 1.0),
    )
    save_figure(fig, pdf, png)
