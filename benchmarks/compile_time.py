"""numba's compilation of a draft curtain case on an empty cache, by compiled function.

    NUMBA_CACHE_DIR=$(mktemp -d) NUMBA_NUM_THREADS=1 python benchmarks/compile_time.py

Runs one case of the quick start's study (``curtain_sweep`` at draft, eps = 0.3,
d_immer/d = 0.5, cut to 0.3 s) through the workbench in this process, into a temporary
workspace, and prints the time numba spent compiling each top-level function (the
functions it compiled for them counted in theirs) and their sum: what each worker of a
study on a fresh clone pays before its first case moves. Run it with an empty
``NUMBA_CACHE_DIR``, or it reads the cache and prints nothing to compile.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

from numba.core import event

from workbench.runner import run_case
from workbench.study import load_study

STUDY = """[study]
name = "compile_time"
scene = "curtain"
fidelity = "draft"
duration = 0.3
[scene]
depth = 0.2
length = 8.2
curtain_x = 4.0
[grid]
epsilon = [0.3]
immersion = [0.5]
"""


class CompileTimes(event.Listener):
    """Seconds numba spent compiling each top-level function (nested compilations inside)."""

    def __init__(self):
        self.open, self.seconds = [], {}

    def on_start(self, ev):
        self.open.append(time.perf_counter())

    def on_end(self, ev):
        start = self.open.pop()
        if not self.open:
            name = ev.data["dispatcher"].py_func.__qualname__
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - start


def main():
    times = CompileTimes()
    event.register("numba:compile", times)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "compile_time.toml"
        path.write_text(STUDY)
        start = time.perf_counter()
        record = run_case(load_study(str(path)).cases[0], str(Path(tmp) / "workspace"))
        wall = time.perf_counter() - start
    print(f"case {record['status']} in {wall:.1f} s, of which numba compiled for {sum(times.seconds.values()):.1f} s")
    for name in sorted(times.seconds, key=times.seconds.get, reverse=True):
        print(f"  {times.seconds[name]:6.2f} s  {name}")


if __name__ == "__main__":
    main()
