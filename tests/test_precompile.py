"""The workers' shared compilation (``workbench/precompile.py``): ``kernels.json`` lists
exactly the functions and argument types a curtain case compiles, so that a worker's share
is what its cases call; a share that cannot compile costs time only."""
import json
import os
import subprocess
import sys

from workbench import precompile, runner

CHECK = """
import json, sys, tempfile
from pathlib import Path
from numba.core import event
from workbench import precompile
from workbench.runner import run_case
from workbench.study import load_study

precompile.precompile(0, 1)                      # the whole list, as one worker's share
log = precompile.CompileLog()
event.register("numba:compile", log)
with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "sample.toml"
    path.write_text(precompile.SAMPLE)
    assert run_case(load_study(str(path)).cases[0], str(Path(tmp) / "ws"))["status"] == "done"
json.dump(log.entries, sys.stdout)
"""


def test_after_its_share_a_worker_compiles_nothing_more(tmp_path):
    """On an empty numba cache, a worker that precompiled the whole list runs the case
    without compiling anything else: a stale list (a kernel renamed fails the precompile;
    one added, or an argument whose type changed, compiles during the case) or an example
    value numba types otherwise fails here. (~20 s: the solver compiled on one thread.)"""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), NUMBA_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    assert json.loads(out.stdout) == [], ("rewrite workbench/kernels.json: NUMBA_CACHE_DIR=$(mktemp -d) "
                                          "NUMBA_NUM_THREADS=1 python benchmarks/compile_time.py --write")


def test_a_share_that_cannot_compile_does_not_stop_the_study(monkeypatch, capsys):
    def stale():
        raise KeyError("solver.operators.renamed_kernel")
    monkeypatch.setattr(precompile, "kernels", stale)
    runner._precompile(0, 2, 1)  # returns: the cases compile what they call
    assert "numba's compilation was not shared out (KeyError" in capsys.readouterr().err
