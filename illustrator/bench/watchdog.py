"""Run a bench's items in a child process, so that one that hangs inside native code
(OpenCASCADE's HLR never returns on some views) costs a timeout, not the whole run.

`watched(work, args, keys, timeout)` runs `work(*args, keys, report)` in a fresh
(spawned) Python; `work` calls `report(key, "step", name)` before each step and
`report(key, "done", value)` when an item is finished. The parent yields (key, value) for
finished items and (key, Failure) for items whose step gave no sign of life within
`timeout` seconds, raised, or took the child down; after a hang or a crash a new child
takes the items left.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Failure:
    step: str
    reason: str


def _child(work: Callable, args: tuple, keys: list, channel) -> None:
    # A pipe, not a queue: a queue's feeder thread needs the GIL, which native code that
    # hangs may hold, and the parent would then name a stale step.
    def report(key, kind: str, value) -> None:
        channel.send((key, kind, value))

    try:
        work(*args, keys, report)
    except BaseException as error:  # noqa: BLE001 - every failure goes to the parent
        channel.send((None, "fatal", f"{type(error).__name__}: {error}"))
    channel.send((None, "end", None))
    channel.close()


def watched(work: Callable, args: tuple, keys: list, timeout: float):
    context = multiprocessing.get_context("spawn")  # no inherited OCC or thread state
    left = list(keys)
    while left:
        channel, child_end = context.Pipe(duplex=False)
        child = context.Process(target=_child, args=(work, args, left, child_end), daemon=True)
        child.start()
        child_end.close()
        current, step = left[0], "start"
        try:
            while left:
                if not channel.poll(timeout):
                    left.remove(current)
                    yield current, Failure(step, f"no answer in {timeout:g} s")
                    break
                try:
                    key, kind, value = channel.recv()
                except EOFError:  # the child died (a crash in native code)
                    child.join()
                    left.remove(current)
                    yield current, Failure(step, f"the process died (exit code {child.exitcode})")
                    break
                if kind == "step":
                    current, step = key, value
                elif kind == "done":
                    left.remove(key)
                    yield key, value
                elif kind == "failed":
                    left.remove(key)
                    yield key, Failure(step, value)
                elif kind == "fatal":
                    for k in left:
                        yield k, Failure(step, value)
                    left = []
                elif kind == "end":
                    for k in left:
                        yield k, Failure(step, "the child ended without it")
                    left = []
        finally:
            if child.is_alive():
                child.kill()
            child.join()
            channel.close()
