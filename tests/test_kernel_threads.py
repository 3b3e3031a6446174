"""The kernel's batches run on a pool of worker threads kept between calls
(kernel/parallel.hpp). Python threads may call the kernel at once (it releases the GIL),
and a forked child has none of its parent's threads: either way every batch must still
give the answers one call alone gives, and end. The benches' one-core timings must hold
the workers to that core too."""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator.bench.timing import one_core
from illustrator.roots import roots_batch

TEAPOT = Path(__file__).resolve().parents[1] / "samples" / "teapot.bpt"

# Calls that have not ended in this many seconds hang (they take about one).
CALL_TIMEOUT = 60.0


@pytest.fixture(scope="module")
def teapot():
    return importers.load(TEAPOT)


def _rays(scene, n: int, seed: int):
    """n random rays through the middle half of the scene's box, from outside it."""
    rng = np.random.default_rng(seed)
    lo, hi = scene.bounding_box()
    centre, size = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    targets = centre + 0.25 * (hi - lo) * rng.uniform(-1, 1, size=(n, 3))
    return targets - 2.0 * size * directions, directions


def _polynomials(n: int, seed: int):
    """n random quintics in Bernstein form on [0, 1]."""
    return np.random.default_rng(seed).normal(size=(n, 6))


def _hits(scene, origins, directions):
    hits = scene.intersect(origins, directions)
    return np.column_stack([hits.t, hits.face, hits.patch, hits.u, hits.v, hits.normal])


def test_python_threads_calling_at_once_get_the_answers_of_one_call(teapot):
    origins, directions = _rays(teapot, 20000, 1)
    coeffs = _polynomials(20000, 2)
    expected_hits = _hits(teapot, origins, directions)
    expected_roots = roots_batch(coeffs, tol=1e-12)
    failures = []

    def call(k: int):
        try:
            for _ in range(4):
                if k % 2:
                    got = _hits(teapot, origins, directions)
                    if not np.array_equal(got, expected_hits, equal_nan=True):
                        failures.append(f"thread {k}: hits differ")
                else:
                    got = roots_batch(coeffs, tol=1e-12)
                    if not all(np.array_equal(a, b, equal_nan=True) for a, b in zip(got, expected_roots)):
                        failures.append(f"thread {k}: roots differ")
        except Exception as error:  # noqa: BLE001 - reported below, with its thread
            failures.append(f"thread {k}: {error!r}")

    threads = [threading.Thread(target=call, args=(k,), daemon=True) for k in range(6)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + CALL_TIMEOUT
    for t in threads:
        t.join(max(0.0, deadline - time.monotonic()))
    assert not any(t.is_alive() for t in threads), "a kernel call did not end"
    assert not failures, failures


def _child_hits(queue, origins, directions):
    scene = importers.load(TEAPOT)
    queue.put(_hits(scene, origins, directions))


def test_a_forked_child_runs_batches_after_its_parent_did(teapot):
    origins, directions = _rays(teapot, 20000, 3)
    expected = _hits(teapot, origins, directions)  # the parent's pool is running now
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    with warnings.catch_warnings():
        # Python 3.12 warns that forking a process with threads may deadlock: the
        # kernel's pool is what this test forks from on purpose.
        warnings.simplefilter("ignore", DeprecationWarning)
        child = context.Process(target=_child_hits, args=(queue, origins, directions))
        child.start()
    got = queue.get(timeout=CALL_TIMEOUT)
    child.join(CALL_TIMEOUT)
    assert not child.is_alive(), "the forked child did not end"
    assert child.exitcode == 0
    assert np.array_equal(got, expected, equal_nan=True)


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity") or (os.cpu_count() or 1) < 2,
                    reason="pins threads to one of several CPUs (Linux)")
def test_one_core_holds_the_pool_workers_too(teapot):
    """The benches' one-core rows (timing.one_core) must run the kernel's worker
    threads, started by earlier calls, on that core as well, and free them after."""
    origins, directions = _rays(teapot, 5000, 4)
    _hits(teapot, origins, directions)  # the pool's workers exist from here on
    saved = os.sched_getaffinity(0)
    with one_core() as pinned:
        assert pinned
        inside = {tid: os.sched_getaffinity(int(tid)) for tid in os.listdir("/proc/self/task")}
    after = {tid: os.sched_getaffinity(int(tid)) for tid in os.listdir("/proc/self/task")}
    assert len(inside) > 1
    assert all(cpus == {min(saved)} for cpus in inside.values()), inside
    assert all(cpus == saved for cpus in after.values()), after
