"""Does the faces' wall-pressure probe make the curtain force's oscillation, or does the
water beside the faces carry it?

    python benchmarks/results/oscillation_tries/probe_support.py EPSILON IMMERSION

face_loads.py's scene at d/12 (d = 0.2 m, 10 m flume, curtain at 4 m), stepped from 0 to
2.6 s. Every step from 1.4 s the net force is read four ways: the faces' wall pressures
as ``operators.wall_pressure`` takes them (the Shepard average of P_f + grad P_f . (r_w -
r_f) over the water within 2h), the same over the water within 1.5 h and within h, and the
stored force (``state.p`` on the faces, which the first must equal). Prints, in rho g d^2,
each reading's raw and tau/4 running-mean maxima and face_loads.py's oscillation measure
(docs/curtain_cases.md, "The oscillation is the curtain's").
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from face_loads import D, G, RHO, curtain_state, wobble  # noqa: E402
from solver.operators import wall_pressure  # noqa: E402
from workbench.analysis import running_mean  # noqa: E402

eps, imm = float(sys.argv[1]), float(sys.argv[2])
fractions = [1.0, 0.75, 0.5]  # of h: the probe's kernel reaches 2h, 1.5h, h
st, parts, sea, lee = curtain_state(12.0, eps, imm, {})
l0 = parts.spacing
faces = np.concatenate([sea, lee])
rows, t = [], 0.0
while t < 2.6:
    dt = st.time_step()
    st.advance(dt)
    t += dt
    if t >= 1.4:
        row = [t]
        for f in fractions:
            out = np.zeros(faces.size)
            wall_pressure(st.xs, st.ys, st.p, st.gx, st.gy, st.nf, faces, st.side, st.curtain, st.table, st.count,
                          st.weight, f * st.h, st.kernel, st.num.rho0, out)
            row.append((out[:sea.size].sum() - out[sea.size:].sum()) * l0)
        row.append((st.p[sea].sum() - st.p[lee].sum()) * l0)
        rows.append(row)
a = np.array(rows).T
tau = np.sqrt(D / G)
print(f"curtain eps {eps:g}, d_immer/d {imm:g}, d/12, t = 1.4-2.6 s (forces in rho g d^2)")
for name, net in zip([f"probe within {2 * f:g}h" for f in fractions] + ["stored"], a[1:] / (RHO * G * D * D)):
    mean = running_mean(a[0], net, 0.25 * tau)
    print(f"{name:18s} raw maximum {net.max():.3f}, running-mean maximum {mean.max():.3f}, "
          f"raw/mean {net.max() / mean.max():.2f}, oscillation rms {wobble(a[0], net).std():.4f}")
