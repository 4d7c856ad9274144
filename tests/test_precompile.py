"""The workers' shared compilation (``workbench/precompile.py``): ``kernels.json`` lists
exactly the functions and argument types a curtain case compiles, so that a worker's share
is what its cases call and nothing else."""
import json
import subprocess
import sys

from workbench import precompile

CHECK = """
import importlib, json, pkgutil, sys, tempfile
from pathlib import Path
from numba.core.registry import CPUDispatcher
import solver
from solver.threads import Threaded
from workbench import precompile
from workbench.runner import run_case
from workbench.study import load_study

precompile.precompile(0, 1)                      # the whole list, as one worker's share
with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "sample.toml"
    path.write_text(precompile.SAMPLE)
    assert run_case(load_study(str(path)).cases[0], str(Path(tmp) / "ws"))["status"] == "done"
seen = []
for info in pkgutil.iter_modules(solver.__path__):
    module = importlib.import_module(f"solver.{info.name}")
    for name, f in vars(module).items():
        if getattr(f, "__module__", None) != module.__name__:
            continue
        forms = f.forms.values() if isinstance(f, Threaded) else [f] if isinstance(f, CPUDispatcher) else []
        seen += [[f"{module.__name__}.{name}", [precompile.spec(t) for t in sig]]
                 for d in forms for sig in d.signatures]
json.dump(seen, sys.stdout)
"""


def test_the_kernel_list_is_what_a_curtain_case_compiles():
    """After a worker's precompile and a case, every solver function holds the signatures
    the list gives it and no others: a stale list (a kernel renamed, an argument's type
    changed, one added) or an example value numba types otherwise fails here."""
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    compiled = sorted(json.dumps(x) for x in json.loads(out.stdout))
    listed = sorted(json.dumps([e["function"], e["args"]]) for e in precompile.kernels())
    assert compiled == listed, ("rewrite workbench/kernels.json: NUMBA_CACHE_DIR=$(mktemp -d) NUMBA_NUM_THREADS=1 "
                                "python benchmarks/compile_time.py --write")

