"""An animation of one case's particle field (the study's ``[report] animate`` case): a
GIF through matplotlib's Pillow writer, kept under 10 MB."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.animation import FuncAnimation, PillowWriter

from .curtain import draw_particles
from .stored import StoredCase
from .style import STYLE

MAX_BYTES = 10 * 2**20
FPS = 8


def animate_case(c: StoredCase, path: Path) -> Path | None:
    """Write the GIF; None when the case has no snapshots. Halves the frame rate of
    what is shown (every other frame) until the file fits MAX_BYTES."""
    snaps = c.snapshots()
    if snaps is None or not c.complete:
        return None
    times = snaps.t.values
    step = 1
    while True:
        with plt.rc_context(STYLE):
            fig, ax = plt.subplots(figsize=(8.0, 2.4))
            frames = list(range(0, times.size, step))

            def draw(k):
                ax.clear()
                draw_particles(ax, c, k, snaps)
                ax.set(xlabel="(x − x_curtain) / d", ylabel="y / d")
                ax.set_title(f"{c.label()}: t/τ = {times[k] / c.tau:5.1f}   (colour: p/(ρ g d) 0-1.5; "
                             f"vertical exaggeration 4×)", loc="left")
                return ()

            path.parent.mkdir(parents=True, exist_ok=True)
            FuncAnimation(fig, draw, frames=frames, blit=False).save(path, writer=PillowWriter(fps=FPS), dpi=110)
            plt.close(fig)
        if path.stat().st_size <= MAX_BYTES or step >= 8:
            return path
        step *= 2
