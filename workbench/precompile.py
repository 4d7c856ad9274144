"""numba's compilation shared out between a study's workers.

On a fresh clone each worker of a study compiled the whole solver before its first case
moved (about 19 s of a draft curtain case's 22 s on one thread, ``benchmarks/
compile_time.py``), and the workers compiled the same functions at the same time. Here
each worker first compiles its share of the solver's functions into numba's on-disk cache
(``precompile``) and loads the others' shares from it when its first case calls them: two
workers on a cold cache reached the end of a 0.3 s draft curtain case in 17.4-17.8 s
instead of 26.4-27.4 s. On a warm cache a share is loaded, not compiled.

``kernels.json`` lists the functions a curtain case compiles, in the order it compiles
them, each with the argument types it is called with and its compile time (the shares are
balanced by it). ``NUMBA_CACHE_DIR=$(mktemp -d) NUMBA_NUM_THREADS=1 python
benchmarks/compile_time.py --write`` rewrites it from a run of ``SAMPLE``;
``tests/test_precompile.py`` fails when it no longer matches what the solver compiles.
A function a scene calls with other types, or one the list lacks, is compiled at its
first call, as before.
"""
from __future__ import annotations

import importlib
import json
import re
import time
from pathlib import Path

import numba
import numpy as np
from numba.core import event, types

from solver.threads import Threaded

KERNELS = Path(__file__).with_name("kernels.json")

SAMPLE = """[study]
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
"""  # the quick start's case at eps 0.3, d_immer/d 0.5, cut to 0.3 s

_ARRAY = re.compile(r"array\((\w+), (\d)d, C\)")


class CompileLog(event.Listener):
    """Each top-level compilation numba makes (the functions compiled for it counted in
    its seconds): ``entries``, dicts of function, args (``spec``) and seconds."""

    def __init__(self):
        self.open, self.entries = [], []

    def on_start(self, ev):
        self.open.append(time.perf_counter())

    def on_end(self, ev):
        start = self.open.pop()
        if not self.open:
            func = ev.data["dispatcher"].py_func
            self.entries.append({"function": f"{func.__module__}.{func.__qualname__.removesuffix('__one_thread')}",
                                 "args": [spec(t) for t in ev.data["args"]],
                                 "seconds": round(time.perf_counter() - start, 2)})


def spec(t) -> str | dict:
    """A numba argument type as JSON: 'array(float64, 1d, C)', 'int64', or a tuple
    {"tuple": [...]} with its class for a named one."""
    if isinstance(t, types.BaseTuple):
        out = {"tuple": [spec(x) for x in t.types]}
        if isinstance(t, types.BaseNamedTuple):
            out["class"] = f"{t.instance_class.__module__}.{t.instance_class.__qualname__}"
        return out
    plain = isinstance(t, (types.Number, types.Boolean)) or (isinstance(t, types.Array) and t.layout == "C")
    if not plain:
        raise TypeError(f"{t} has no spec (C-contiguous arrays, numbers, booleans and tuples of them)")
    return str(t)


def example(s):
    """A value numba types as ``spec`` s (a one-element array, a zero, a tuple of them)."""
    if isinstance(s, dict):
        items = tuple(example(x) for x in s["tuple"])
        return _named(s["class"])(*items) if "class" in s else items
    array = _ARRAY.fullmatch(s)
    if array:
        return np.zeros((1,) * int(array[2]), np.dtype(array[1]))
    return np.dtype(s).type(0)


def _named(path: str):
    module, name = path.rsplit(".", 1)
    return getattr(importlib.import_module(module), name)


def dispatcher(function: str):
    """The numba dispatcher behind ``function`` ('module.name'): a threaded function's form
    for numba's current thread count."""
    f = _named(function)
    return f.form(numba.get_num_threads() > 1) if isinstance(f, Threaded) else f


def shares(entries: list, n: int) -> list[int]:
    """The share (0 .. n-1) of each entry: in order, each to the least loaded so far."""
    load, out = [0.0] * n, []
    for e in entries:
        k = load.index(min(load))
        load[k] += e["seconds"]
        out.append(k)
    return out


def kernels() -> list:
    """The entries of ``kernels.json``."""
    return json.loads(KERNELS.read_text())


def precompile(share: int, n: int) -> None:
    """Compile (or load from numba's cache) share ``share`` of ``n`` of ``kernels.json``,
    for numba's current thread count."""
    entries = kernels()
    for e, k in zip(entries, shares(entries, n)):
        if k == share:
            dispatcher(e["function"]).compile(tuple(numba.typeof(example(a)) for a in e["args"]))


def write(entries: list) -> None:
    KERNELS.write_text("[\n" + ",\n".join(json.dumps(e) for e in entries) + "\n]\n")
