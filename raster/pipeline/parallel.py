"""Parallel: the worker threads that run each stage's compiled work items on every core.

A stage is a compiled function `kernel(counter, ...)` made with
@njit(nogil=True): it takes work items (vertex blocks, face chunks, tiles) by
`next_item(counter)` until none are left, each item writing only its own
outputs. `run(kernel, ...)` calls it at once on the calling thread and on the
pool's other threads, which share one counter, and returns when all are done.
Items go to whichever thread is free (a core busy with another process
delays one item, not half the frame), and the result is the same for any
number of threads.

Why not Numba's prange: its parallel loops compile slowly (each re-optimises
everything its body calls: about 12 of the first render's 26 s), need a
threading layer (GNU OpenMP kills a forked child at its first loop; workqueue
must not be entered by two threads), and drop writes to tuples' arrays. Plain
threads around nogil functions have none of that: after a fork the child
starts its own threads, and renders from several threads share the pool.

The number of threads is Numba's: numba.set_num_threads(n) or NUMBA_NUM_THREADS
(by default the machine's cores).
"""

import os
import queue
import threading

import numba
import numba.np.ufunc.parallel as _numba_parallel
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from ._jit import njit


@intrinsic
def _fetch_add(typingctx, counter):
    """counter[0] += 1, atomically; returns the value before (LLVM's atomicrmw add)."""
    def codegen(context, builder, signature, args):
        array = context.make_array(signature.args[0])(context, builder, args[0])
        pointer = cgutils.get_item_pointer(context, builder, signature.args[0], array,
                                           [context.get_constant(types.intp, 0)])
        return builder.atomic_rmw("add", pointer, context.get_constant(types.int64, 1), "monotonic")
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64):
        return None
    return types.int64(counter), codegen


@njit(cache=True, inline="always")
def next_item(counter):
    """The next work item of the stage whose shared counter this is."""
    return _fetch_add(counter)


def num_threads():
    """The number of threads a render uses: Numba's setting, so that numba.set_num_threads and
    NUMBA_NUM_THREADS work as they do for Numba's own parallel code."""
    if _numba_parallel._is_initialized:  # numba.set_num_threads has been called (it starts Numba's threads)
        return numba.get_num_threads()
    return max(1, numba.config.NUMBA_NUM_THREADS)


class _Pool:
    """Daemon threads, each running the kernels put on its queue."""

    def __init__(self):
        self._workers = []
        self._lock = threading.Lock()

    def run(self, kernel, args, helpers):
        with self._lock:
            while len(self._workers) < helpers:
                tasks = queue.SimpleQueue()
                thread = threading.Thread(target=_serve, args=(tasks,), name="raster-worker", daemon=True)
                thread.start()
                self._workers.append(tasks)
            workers = self._workers[:helpers]
        done = queue.SimpleQueue()
        for tasks in workers:
            tasks.put((kernel, args, done))
        failure = None
        try:
            kernel(*args)
        finally:
            # every helper must be finished with the buffers before the caller moves on
            for _ in workers:
                error = done.get()
                failure = failure or error
        if failure is not None:
            raise failure


def _serve(tasks):
    while True:
        kernel, args, done = tasks.get()
        try:
            kernel(*args)
        except BaseException as exc:  # handed to the caller, which raises it
            done.put(exc)
        else:
            done.put(None)


_pool = _Pool()


def _after_fork():
    # the parent's threads do not exist in a forked child: start afresh
    global _pool
    _pool = _Pool()


os.register_at_fork(after_in_child=_after_fork)


def run(kernel, items, *args):
    """Run `kernel(counter, *args)` on num_threads() threads sharing one counter of `items` work items."""
    counter = np.zeros(1, dtype=np.int64)
    helpers = min(num_threads(), items) - 1
    if helpers <= 0:
        kernel(counter, *args)
    else:
        _pool.run(kernel, (counter,) + args, helpers)
