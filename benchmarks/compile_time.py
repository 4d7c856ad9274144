"""numba's compilation of a draft curtain case on an empty cache, by compiled function.

    NUMBA_CACHE_DIR=$(mktemp -d) NUMBA_NUM_THREADS=1 python benchmarks/compile_time.py [--write]

Runs one case of the quick start's study (``curtain_sweep`` at draft, eps = 0.3,
d_immer/d = 0.5, cut to 0.3 s: ``workbench.precompile.SAMPLE``) through the workbench in
this process, into a temporary workspace, and prints the time numba spent compiling each
top-level function (the functions it compiled for them counted in theirs) and their sum:
what each worker of a study on a fresh clone would pay before its first case moves if it
compiled alone (``workbench/precompile.py`` shares it out). ``--write`` rewrites
``workbench/kernels.json``, the list the workers share, from this run. Run it with an
empty ``NUMBA_CACHE_DIR``, or it reads the cache and prints nothing to compile.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from numba.core import event

from workbench import precompile
from workbench.runner import run_case
from workbench.study import load_study


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="rewrite workbench/kernels.json from this run")
    args = ap.parse_args()
    log = precompile.CompileLog()
    event.register("numba:compile", log)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "compile_time.toml"
        path.write_text(precompile.SAMPLE)
        start = time.perf_counter()
        record = run_case(load_study(str(path)).cases[0], str(Path(tmp) / "workspace"))
        wall = time.perf_counter() - start
    seconds = {}
    for e in log.entries:
        seconds[e["function"]] = seconds.get(e["function"], 0.0) + e["seconds"]
    print(f"case {record['status']} in {wall:.1f} s, of which numba compiled for {sum(seconds.values()):.1f} s")
    for name in sorted(seconds, key=seconds.get, reverse=True):
        print(f"  {seconds[name]:6.2f} s  {name}")
    if args.write:
        if not log.entries:
            raise SystemExit("nothing was compiled: run with an empty NUMBA_CACHE_DIR")
        precompile.write(log.entries)
        print(f"wrote {precompile.KERNELS} ({len(log.entries)} functions)")


if __name__ == "__main__":
    main()
