"""What every figure shares: saving, axis units, one colour and line style per variant (the same
in every figure), and a heatmap that prints its numbers in the cells."""

from __future__ import annotations

import os
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 110
# Ten colours (matplotlib's tab10) times four line styles: 40 variants before a pair repeats,
# and even then neighbours in the variant list differ in both.
COLOURS = [plt.get_cmap("tab10")(i) for i in range(10)]
STYLES = ["-", "--", "-.", ":"]


def save(fig, outdir: str, name: str) -> str:
    path = os.path.join(outdir, name)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path


def unit(units: str) -> str:
    return f" [{units}]" if units else " [-]"


def variant_style(index: int) -> dict:
    """Colour and line style of the variant at `index` in the file's variant list."""
    return {"color": COLOURS[index % len(COLOURS)],
            "linestyle": STYLES[(index // len(COLOURS) + index) % len(STYLES)]}


def heatmap(ax, values: np.ndarray, rows: Sequence[str], cols: Sequence[str],
            text: Optional[Sequence[Sequence[str]]] = None, cmap: str = "viridis",
            vmin: Optional[float] = None, vmax: Optional[float] = None, fontsize: int = 7):
    """imshow with each cell's number (or `text`) written in it, in black or white by the
    cell's brightness so it stays readable."""
    values = np.asarray(values, dtype=float)
    im = ax.imshow(values, cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
    ax.set_xticks(range(len(cols)), cols, rotation=30, ha="right", fontsize=fontsize)
    ax.set_yticks(range(len(rows)), rows, fontsize=fontsize)
    norm, cm = im.norm, im.get_cmap()
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            v = values[i, j]
            label = text[i][j] if text is not None else ("" if np.isnan(v) else f"{v:.2g}")
            if not label:
                continue
            r, g, b, _ = cm(norm(v)) if np.isfinite(v) else (1, 1, 1, 1)
            ink = "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"
            ax.text(j, i, label, ha="center", va="center", fontsize=fontsize, color=ink)
    return im
