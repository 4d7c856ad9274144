"""An animation of one case's particle field (the study's ``[report] animate`` case): a
GIF written by Pillow (matplotlib's own dependency), kept under 10 MB.

The axes, the curtain and the labels are drawn once; each frame restores that background
and draws only the particles and the title onto it (matplotlib's blitting). Drawing each
frame whole, as matplotlib's ``FuncAnimation.save`` does (twice a frame), took 15 of the
quick start's 22 s of report for 65 frames."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

from .curtain import PRESSURE_MAX, VERTICAL_EXAGGERATION, draw_particles, particle_field
from .stored import StoredCase
from .style import STYLE

MAX_BYTES = 10 * 2**20
FPS = 8
DPI = 110


def frames(c: StoredCase, snaps) -> list:
    """One image per snapshot (PIL, 256 colours by the fast octree: Pillow's default
    quantizer took 1.8 of the quick start's 4.4 s of animation when writing the GIF, the
    octree 0.3 s, no difference to see)."""
    times = snaps.t.values
    images = []
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(8.0, 2.4), dpi=DPI)
        art = draw_particles(ax, c, 0, snaps)
        ax.set(xlabel="(x − x_curtain) / d", ylabel="y / d")
        title = ax.set_title(" ", loc="left")
        art.set_animated(True)
        title.set_animated(True)
        fig.canvas.draw()
        background = fig.canvas.copy_from_bbox(fig.bbox)
        for k in range(times.size):
            x, y, p = particle_field(c, k, snaps)
            art.set_offsets(np.column_stack([x, y]))
            art.set_array(p)
            title.set_text(f"{c.label()}: t/τ = {times[k] / c.tau:5.1f}   (colour: p/(ρ g d) 0-{PRESSURE_MAX:g}; "
                           f"vertical exaggeration {VERTICAL_EXAGGERATION:g}×)")
            fig.canvas.restore_region(background)
            ax.draw_artist(art)
            ax.draw_artist(title)
            images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("RGB")
                          .quantize(method=Image.Quantize.FASTOCTREE))
        plt.close(fig)
    return images


def animate_case(c: StoredCase, path: Path) -> Path | None:
    """Write the GIF; None when the case has no snapshots. Halves the frame rate of
    what is shown (every other frame) until the file fits MAX_BYTES."""
    snaps = c.snapshots()
    if snaps is None or not c.complete:
        return None
    images = frames(c, snaps)
    path.parent.mkdir(parents=True, exist_ok=True)
    step = 1
    while True:
        shown = images[::step]
        shown[0].save(path, save_all=True, append_images=shown[1:], duration=round(1000 / FPS), loop=0)
        if path.stat().st_size <= MAX_BYTES or step >= 8:
            return path
        step *= 2
