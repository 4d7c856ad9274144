"""Is the curtain force's lattice-rate oscillation locked to the lattice phase of the rows
of water sliding under the tip (or down the seaward face, or over the bed)?

    python benchmarks/results/oscillation_tries/lattice_phase.py L0_FRACTION EPSILON IMMERSION

face_loads.py's scene (d = 0.2 m, 10 m flume, curtain at 4 m), stepped from 0 to 2.6 s.
Every step from 1.4 s: the net force on the curtain and, for each group of water particles
below, the lattice order parameter Z = mean exp(2 pi i q / l0) of their coordinate q along
the flow (x under the tip and over the bed, y beside the faces). Prints the force's
oscillation (less its tau-wide and tau/2-wide running means, smoothed over tau/20), and for
each group |Z|, the rate at which Z turns (one turn a spacing the row advances) and the
largest |correlation| of Re(Z e^(-i phi)) with the force's oscillation over phi
(docs/curtain_cases.md, "The oscillation is the curtain's").
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from face_loads import D, G, RHO, curtain_state, wobble  # noqa: E402
from workbench.analysis import running_mean  # noqa: E402

frac, eps, imm = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
start, end = 1.4, 2.6
st, parts, sea, lee = curtain_state(frac, eps, imm, {})
l0, cx, tip, nf = parts.spacing, parts.curtain_x, parts.curtain_tip, parts.n_fluid
k = 2 * np.pi / l0
groups = {  # name: (selector on x, y) and the coordinate whose lattice phase is taken
    "row1 under tip": (lambda x, y: (y < tip) & (y > tip - l0) & (np.abs(x - cx) < 2 * l0), 'x'),
    "row2 under tip": (lambda x, y: (y < tip - l0) & (y > tip - 2 * l0) & (np.abs(x - cx) < 2 * l0), 'x'),
    "bed row in gap": (lambda x, y: (y < l0) & (np.abs(x - cx) < 2 * l0), 'x'),
    "seaward column by face": (lambda x, y: (x < cx - 0.5 * l0) & (x > cx - 1.5 * l0) & (y > tip) & (y < tip + 4 * l0), 'y'),
    "lee column by face": (lambda x, y: (x > cx + 0.5 * l0) & (x < cx + 1.5 * l0) & (y > tip) & (y < tip + 4 * l0), 'y'),
}
t, rows, Z = 0.0, [], {g: [] for g in groups}
while t < end:
    dt = st.time_step(); st.advance(dt); t += dt
    if t >= start:
        rows.append((t, st.p[sea].sum() * l0 - st.p[lee].sum() * l0))
        x, y = st.x[:nf], st.y[:nf]
        for g, (sel, c) in groups.items():
            m = sel(x, y)
            q = (x if c == 'x' else y)[m]
            Z[g].append(np.mean(np.exp(1j * k * q)) if q.size else 0j)
t, net = np.array(rows).T
net /= RHO * G * D * D
tau = np.sqrt(D / G)
wob = wobble(t, net)
mean = running_mean(t, net, 0.25 * tau)
print(f"d/{frac:g} eps {eps} imm {imm}: {t.size} steps, osc rms {wob.std():.4f} ({wob.std()/mean.max():.3f} of F_max), raw/mean {net.max()/mean.max():.2f}")
fast = running_mean(t, net - running_mean(t, net, 0.5 * tau), 0.05 * tau)  # periods below ~tau/2: the lattice band
print(f"  lattice band (tau/20 to tau/2): rms {fast.std():.4f} ({fast.std()/mean.max():.3f} of F_max)")
for label, sig in (("tau/20-tau", wob), ("tau/20-tau/2", fast)):
    w = (sig - sig.mean()) / sig.std()
    print(f" correlations with the force's oscillation over {label}:")
    for g, z in Z.items():
        z = np.array(z)
        a = np.abs(z)
        # the lattice phase signal, smoothed like the force's oscillation
        zr = running_mean(t, z.real, 0.05 * tau); zi = running_mean(t, z.imag, 0.05 * tau)
        best = 0.0
        for phi in np.linspace(0, np.pi, 36, endpoint=False):
            s = zr * np.cos(phi) + zi * np.sin(phi)
            if s.std() > 0:
                best = max(best, abs(np.corrcoef(w, s)[0, 1]))
        # the phase's rotation rate: periods per second
        ph = np.unwrap(np.angle(z))
        rate = (ph[-1] - ph[0]) / (2 * np.pi) / (t[-1] - t[0])
        print(f"  {g:24s} |Z| mean {a.mean():.3f}  best |corr| with the oscillation {best:.2f}  "
              f"lattice periods/s {rate:+.1f} (period {abs(1/rate)/tau if rate else 0:.3f} tau)")
# the force oscillation's dominant period, each band
f = np.fft.rfftfreq(t.size, np.mean(np.diff(t)))
for label, sig, longest in (("tau/20-tau", wob, 1.0), ("tau/20-tau/2", fast, 0.5)):
    band = (f > 1 / (longest * tau)) & (f < 20 / tau)
    P = np.abs(np.fft.rfft(sig - sig.mean()))**2
    print(f"  spectral peak over {label}: period {1/f[band][np.argmax(P[band])]/tau:.3f} tau")
