"""Drawing of the E6 maps (scripts/e6.py `maps`): one categorical colour per stance status, the
linear stability boundaries over the cells, the legend outside the panels (docs/figures.md).

Text: every font is at least 10 pt and the figures are saved at DPI = 100 px/in, so the smallest
text is 10 / 72 * 100 = 13.9 px, at least the 13.3 px that 10 pt takes at 100 % zoom on a
96 px/in screen.
"""
from __future__ import annotations

DPI = 100
FONT = {"title": 13, "panel": 11, "label": 11, "tick": 10, "legend": 10, "note": 10}
# The status of a cell: its colour and its legend text ({limit}: the sway limit in deg). `settled`
# (the CSVs before the stance statuses) is drawn as `upright`.
STATUS = {
    "upright": ("#a1d99b", "upright: stands, sway settles within {limit:g} deg"),
    "swaying": ("#fdae6b", "swaying: stands, sway beyond {limit:g} deg (entrained, bounded or leaning)"),
    "growing": ("#cb181d", "growing: stands at the end, sway growing"),
    "toppled": ("#737373", "toppled: |theta| = 30 deg before the end"),
    "failed": ("#000000", "failed: the run stopped with an error"),
}
ALIASES = {"settled": "upright"}
ORDER = list(STATUS)
# The sway limit of `upright` (deg): the status definition's (src/sweep/status.rs).
SWAY_LIMIT_DEG = 5.0
LINES = {"linear": ("solid", 1.8, "linear stability boundary (Re s = 0)"),
         "concentric": ("dashed", 1.2, "boundary, both muscles concentric"),
         "eccentric": ("dotted", 1.4, "boundary, both muscles eccentric")}


def status_of(s: str) -> str:
    """The stance status a CSV status is drawn as ('' for a missing cell)."""
    s = ALIASES.get(s, s)
    return s if s in STATUS else ""


def half_cell(v) -> float:
    """Half the spacing of a sorted grid axis, for the image extent; 0.5 on an axis of one value
    (a partial map of one row or column)."""
    return (v[1] - v[0]) / 2 if len(v) > 1 else 0.5


def style(ax, title, xlabel, ylabel):
    ax.set_title(title, fontsize=FONT["panel"])
    ax.set_xlabel(xlabel, fontsize=FONT["label"])
    ax.set_ylabel(ylabel, fontsize=FONT["label"])
    ax.tick_params(labelsize=FONT["tick"])


def heat(ax, xs, ys, grid, title, xlabel, ylabel, marks=(), linear=None):
    """grid[(x, y)] = (status, t_end, peak): each cell coloured by its status (STATUS), white
    where missing. `linear`: {name: (Z, style)} with Z[i, j] the rightmost real part at
    (xs[j], ys[i]); its zero contour (the linear stability boundary) is drawn over the cells.
    Returns the statuses present."""
    import matplotlib.colors as mcolors
    import matplotlib.patheffects as patheffects
    import numpy as np
    if not xs or not ys:
        style(ax, f"{title} (no results yet)", xlabel, ylabel)
        return set()
    C = np.full((len(ys), len(xs)), len(ORDER), dtype=float)
    seen = set()
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            s = status_of(grid.get((x, y), ("",))[0])
            if s:
                C[i, j] = ORDER.index(s)
                seen.add(s)
    dx, dy = half_cell(xs), half_cell(ys)
    ext = [xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy]
    cmap = mcolors.ListedColormap([STATUS[s][0] for s in ORDER] + ["white"])
    ax.imshow(C, origin="lower", extent=ext, aspect="auto", cmap=cmap, vmin=-0.5, vmax=len(ORDER) + 0.5,
              interpolation="nearest")
    for name, (Z, st) in (linear or {}).items():
        if np.nanmin(Z) < 0 < np.nanmax(Z):
            ls, lw, _ = LINES.get(name, ("solid", st.get("lw", 1.6), ""))
            cs = ax.contour(xs, ys, Z, levels=[0.0], colors="k", linewidths=lw, linestyles=ls)
            # A white rim keeps the line visible on the dark cells (toppled, failed).
            cs.set(path_effects=[patheffects.withStroke(linewidth=lw + 2, foreground="white")])
    for (x, y, label) in marks:
        ax.plot([x], [y], marker="*", ms=15, mec="white", mfc="#2166ac", ls="")
        ax.annotate(label, (x, y), xytext=(5, 5), textcoords="offset points", color="#08306b",
                    fontsize=FONT["note"], fontweight="bold")
    style(ax, title, xlabel, ylabel)
    return seen


def legend(fig, seen=ORDER, linear_names=(), limit=SWAY_LIMIT_DEG, star="paper's gains / E5 calibration"):
    """One legend below the panels: the statuses (all five, so every map reads the same), the
    linear boundaries drawn, the star."""
    import matplotlib.lines as mlines
    import matplotlib.patches as mpatches
    handles = [mpatches.Patch(facecolor=STATUS[s][0], edgecolor="0.3", label=STATUS[s][1].format(limit=limit))
               for s in ORDER]
    for n in linear_names:
        ls, lw, lab = LINES[n]
        handles.append(mlines.Line2D([], [], color="k", ls=ls, lw=lw, label=lab))
    handles.append(mlines.Line2D([], [], color="#2166ac", marker="*", ms=13, mec="white", ls="", label=star))
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=FONT["legend"], frameon=False)


def suptitle(fig, text):
    fig.suptitle(text, fontsize=FONT["title"])


def save(fig, out, stem):
    for ext in ("png", "svg"):
        fig.savefig(out / f"{stem}.{ext}", dpi=DPI, bbox_inches="tight")
