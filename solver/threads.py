"""Passes compiled two ways, picked by the thread count at each call.

A pass over the particles (``numba.prange`` loops) runs on several threads when numba's
``parallel=True`` compiled it, and on one thread it is no faster than the same loops
compiled plainly (``prange`` is then ``range``): the draft curtain case ran 2.18-2.22 s
both ways on one thread. But the parallel form takes twice as long to compile: the solver
compiled in 40-48 s with it and 24 s without, on a fresh cache. A study's workers run one
thread each when there are as many jobs as cores (the quick start, ``--jobs 2`` on two
cores), so there each worker compiles and runs the plain form; a process on several
threads compiles and runs the parallel one. The two give the same result bit for bit
(``tests/test_threads.py``).

``threaded(**options)`` compiles a function with ``numba.njit(cache=True, **options)``
when ``numba.get_num_threads()`` > 1 at the call, and with ``parallel`` off otherwise; a
threaded function that calls another from compiled code calls the form of the same kind.
Each form is compiled at its first call and cached on disk apart from the other.
"""
import types

import numba


class Threaded:
    """A function and its two compiled forms (see the module's docstring)."""

    def __init__(self, func, options):
        self.func = func
        self.parallel = options.pop("parallel", False)  # whether the form for several threads is numba-parallel
        self.options = options
        self.forms = {}
        self.__doc__ = func.__doc__
        self.__name__ = func.__name__
        self.__qualname__ = func.__qualname__
        self.__module__ = func.__module__

    def form(self, parallel: bool):
        """The dispatcher that runs on several threads (``parallel``) or on one."""
        if parallel not in self.forms:
            self.forms[parallel] = numba.njit(cache=True, parallel=parallel and self.parallel, **self.options)(
                _bound(self.func, parallel))
        return self.forms[parallel]

    def __call__(self, *args):
        return self.form(numba.get_num_threads() > 1)(*args)


def threaded(**options):
    """Decorator: ``Threaded(func, options)`` (``options``: numba.njit's, ``parallel``
    among them for the form on several threads)."""
    return lambda func: Threaded(func, options)


def _bound(func, parallel: bool):
    """A copy of ``func`` whose global threaded functions are their forms of the same kind,
    named apart in the one-thread form (numba's cache keys a compiled function by its
    name and code, not by its options)."""
    names = {name: value.form(parallel) for name, value in func.__globals__.items()
             if isinstance(value, Threaded) and name in func.__code__.co_names}
    copy = types.FunctionType(func.__code__, {**func.__globals__, **names}, func.__name__, func.__defaults__,
                              func.__closure__)
    copy.__qualname__ = func.__qualname__ if parallel else f"{func.__qualname__}__one_thread"
    copy.__doc__ = func.__doc__
    return copy
