"""Run a bench's items in a child process, so that one that hangs inside native code
(OpenCASCADE's HLR never returns on some views) costs a timeout, not the whole run.

`watched(work, args, keys, timeout)` runs `work(*args, keys, report)` in a fresh
(spawned) Python; `work` calls `report(key, "step", name)` before each step and
`report(key, "done", value)` when an item is finished. The parent yields (key, value) for
finished items and (key, Failure) for items whose step gave no sign of life within
`timeout` seconds or raised; after a hang the child is killed and a new one takes the
items left.
"""

from __future__ import annotations

import multiprocessing
import queue
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Failure:
    step: str
    reason: str


def _child(work: Callable, args: tuple, keys: list, channel) -> None:
    def report(key, kind: str, value) -> None:
        channel.put((key, kind, value))

    try:
        work(*args, keys, report)
    except BaseException as error:  # noqa: BLE001 - every failure goes to the parent
        channel.put((None, "fatal", f"{type(error).__name__}: {error}"))
    channel.put((None, "end", None))


def watched(work: Callable, args: tuple, keys: list, timeout: float):
    context = multiprocessing.get_context("spawn")  # no inherited OCC or thread state
    left = list(keys)
    while left:
        channel = context.Queue()
        child = context.Process(target=_child, args=(work, args, left, channel), daemon=True)
        child.start()
        step = "start"
        try:
            while left:
                try:
                    key, kind, value = channel.get(timeout=timeout)
                except queue.Empty:
                    yield left.pop(0), Failure(step, f"no answer in {timeout:g} s")
                    break
                if kind == "step":
                    step = value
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
