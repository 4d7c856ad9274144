"""The report's one style and its one way of saving a figure: PDF (TrueType fonts) and
PNG (150 dpi), both carrying the code commit, the study and the case ids."""
from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "pdf.fonttype": 42, "ps.fonttype": 42, "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9,
    "legend.fontsize": 7.5, "xtick.labelsize": 8, "ytick.labelsize": 8, "axes.grid": True, "grid.alpha": 0.3,
    "lines.linewidth": 1.3, "figure.dpi": 100, "savefig.bbox": "tight",
}
matplotlib.rcParams.update(STYLE)  # text made after a figure is built (titles, labels) follows it too
PNG_DPI = 150
RAW_ALPHA = 0.35  # raw per-step series are drawn thin and light, their running mean on top


def colours(n: int) -> list:
    """n distinguishable colours: tab10 up to ten, then a dark-to-light ramp."""
    if n <= 10:
        return [plt.cm.tab10(i) for i in range(n)]
    return [plt.cm.viridis(v) for v in np.linspace(0.0, 0.85, n)]


def shared_legend(fig, axes, ncol: int = 4):
    """One legend below the panels, gathering every labelled line once."""
    seen = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    fig.legend(list(seen.values()), list(seen), loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=ncol,
               fontsize=7.5, frameon=False)


def figure(*args, **kwargs):
    with plt.rc_context(STYLE):
        return plt.subplots(*args, **kwargs)


def mark_gaps(fig, gaps: list[str]):
    """A note above the figure naming the cases a figure should show but cannot (failed, missing)."""
    if gaps:
        text = "not shown: " + "; ".join(gaps)
        fig.text(0.01, 1.0, text if len(text) < 240 else text[:237] + "...", fontsize=7, color="firebrick",
                 va="bottom", ha="left", wrap=True, gid="gaps")


def save(fig, folder: Path, stem: str, meta: dict) -> list[Path]:
    """Write ``stem``.pdf and ``stem``.png into ``folder``; ``meta`` holds title, study,
    commit and cases."""
    folder.mkdir(parents=True, exist_ok=True)
    subject = f"study {meta['study']}; cases {', '.join(meta['cases'])}"
    source = f"drawn by sph-workbench git {meta['commit']}; results from git {', '.join(meta['result_commits'])}"
    pdf, png = folder / f"{stem}.pdf", folder / f"{stem}.png"
    with plt.rc_context(STYLE):
        fig.savefig(pdf, metadata={"Title": meta["title"], "Subject": subject, "Keywords": source,
                                   "Creator": "sph-workbench report"})
        fig.savefig(png, dpi=PNG_DPI, metadata={"Title": meta["title"], "Description": subject, "Source": source,
                                                "Software": "sph-workbench report"})
    plt.close(fig)
    return [pdf, png]
