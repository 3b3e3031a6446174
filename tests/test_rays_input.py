"""Bad input to scene.intersect: a clear ValueError (InvalidInputError) naming the first
bad ray; t_min > t_max is an empty range, so every ray misses (decided here); huge
batches are fine; nothing crashes or hangs."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator.errors import InvalidInputError

TEAPOT = Path(__file__).resolve().parents[1] / "samples" / "teapot.bpt"


@pytest.fixture(scope="module")
def teapot():
    return importers.load(TEAPOT)


def rays(n=5):
    o = np.tile([0.0, -10.0, 1.5], (n, 1))
    d = np.tile([0.0, 1.0, 0.0], (n, 1))
    return o, d


def test_invalid_input_is_a_value_error():
    assert issubclass(InvalidInputError, ValueError)


@pytest.mark.parametrize("shape", [(5,), (5, 2), (5, 4), (5, 3, 1), (3, 5), ()])
def test_wrong_shape_of_origins(teapot, shape):
    _, d = rays()
    with pytest.raises(InvalidInputError, match="origins"):
        teapot.intersect(np.zeros(shape), d)


@pytest.mark.parametrize("shape", [(5,), (5, 2), (5, 4), (5, 3, 1)])
def test_wrong_shape_of_directions(teapot, shape):
    o, _ = rays()
    with pytest.raises(InvalidInputError, match="directions"):
        teapot.intersect(o, np.ones(shape))


def test_lengths_differ(teapot):
    o, d = rays(5)
    with pytest.raises(InvalidInputError, match="5 origins but 4 directions"):
        teapot.intersect(o, d[:4])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("which", ["origins", "directions"])
def test_non_finite_names_the_first_bad_ray(teapot, bad, which):
    o, d = rays(6)
    target = o if which == "origins" else d
    target[3, 1] = bad
    target[5, 0] = bad
    with pytest.raises(InvalidInputError, match=rf"{which}: ray 3 is not finite"):
        teapot.intersect(o, d)


def test_zero_direction_names_the_first_bad_ray(teapot):
    o, d = rays(6)
    d[2] = 0.0
    d[4] = 0.0
    with pytest.raises(InvalidInputError, match="directions: ray 2 has zero length"):
        teapot.intersect(o, d)


def test_nan_t_range(teapot):
    o, d = rays()
    with pytest.raises(InvalidInputError):
        teapot.intersect(o, d, t_min=np.nan)
    with pytest.raises(InvalidInputError):
        teapot.intersect(o, d, t_max=np.nan)


def test_wrong_length_of_t_range(teapot):
    o, d = rays(5)
    with pytest.raises(ValueError):
        teapot.intersect(o, d, t_min=np.zeros(4))


def test_t_min_above_t_max_misses(teapot):
    o, d = rays()
    assert teapot.intersect(o, d).hit.all()
    h = teapot.intersect(o, d, t_min=20.0, t_max=1.0)
    assert not h.hit.any() and np.all(np.isinf(h.t)) and np.all(h.face == -1) and np.all(h.patch == -1)


def test_t_range_per_ray(teapot):
    o, d = rays(3)
    first = teapot.intersect(o[:1], d[:1]).t[0]
    h = teapot.intersect(o, d, t_min=[0.0, first + 1e-6, 0.0], t_max=[np.inf, np.inf, first - 1e-6])
    assert h.t[0] == first and h.t[1] > first and h.face[2] == -1


def test_empty_batch(teapot):
    h = teapot.intersect(np.zeros((0, 3)), np.zeros((0, 3)))
    assert len(h) == 0 and h.t.shape == (0,) and h.normal.shape == (0, 3)


def test_single_ray_as_a_vector(teapot):
    h = teapot.intersect([0.0, -10.0, 1.5], [0.0, 1.0, 0.0])
    assert len(h) == 1 and h.hit[0]


def test_tiny_and_huge_directions_give_t_in_their_units(teapot):
    o, d = rays(1)
    t = teapot.intersect(o, d).t[0]
    for scale in (1e-150, 1e-8, 1e8, 1e150):
        assert teapot.intersect(o, scale * d).t[0] == pytest.approx(t / scale, rel=1e-12)


def test_far_origins_and_odd_rays_end(teapot):
    # Origins far away, rays along axes and diagonals, inside the model: all must end.
    rng = np.random.default_rng(3)
    o = np.concatenate([rng.normal(size=(1000, 3)) * 1e6, rng.uniform(-3, 3, (1000, 3))])
    d = np.concatenate([-o[:1000] + rng.normal(size=(1000, 3)), np.eye(3)[rng.integers(0, 3, 1000)]])
    start = time.perf_counter()
    h = teapot.intersect(o, d)
    assert time.perf_counter() - start < 10
    assert np.all(np.isfinite(h.t[h.hit])) and np.all(h.face[~h.hit] == -1)


def test_huge_batch(teapot):
    n = 2_000_000
    rng = np.random.default_rng(4)
    o = rng.uniform(-4, 4, (n, 3))
    d = rng.normal(size=(n, 3))
    start = time.perf_counter()
    h = teapot.intersect(o, d)
    seconds = time.perf_counter() - start
    assert len(h) == n and 0.05 < h.hit.mean() < 0.5
    assert seconds < 30, f"{n} rays took {seconds:.1f} s"


def test_non_contiguous_and_integer_input(teapot):
    o = np.zeros((4, 6))
    o[:, ::2] = [0, -10, 1]
    d = np.tile(np.array([0, 1, 0], dtype=np.int64), (4, 1))
    h = teapot.intersect(o[:, ::2], d)
    assert h.hit.all()


def test_one_t_range_for_all_rays_reaches_the_kernel_once(teapot):
    # The binding takes a (1,) range as every ray's; a (2,) range for 3 rays is an error.
    from illustrator import _kernel
    from illustrator.rays import ray_scene

    o, d = rays(3)
    scene = ray_scene(teapot)
    first = teapot.intersect(o[:1], d[:1]).t[0]
    shared = scene.intersect(o, d, np.array([first + 1e-6]), np.array([np.inf]), False)[0]
    each = scene.intersect(o, d, np.full(3, first + 1e-6), np.full(3, np.inf), False)[0]
    assert np.array_equal(shared, each) and np.all(shared > first)
    with pytest.raises(_kernel.InvalidInputError, match="t ranges"):
        scene.intersect(o, d, np.zeros(2), np.full(3, np.inf), False)


def test_recycled_output_blocks_are_neither_shared_nor_stale(teapot):
    # Columns of 300,000 rays (2.4 MB each) come from the kernel's pool of recycled blocks:
    # arrays alive together must not share memory, and a block handed out again is
    # written over entirely, misses included.
    rng = np.random.default_rng(5)
    n = 300_000
    o = rng.uniform(-4, 4, (n, 3))
    d = rng.normal(size=(n, 3))
    first = teapot.intersect(o, d)
    kept = first.t.copy()
    second = teapot.intersect(o[::-1], d[::-1])
    assert not np.shares_memory(first.t, second.t)
    assert np.array_equal(first.t, kept) and np.array_equal(second.t, kept[::-1])
    del first, second
    far = teapot.intersect(o + [1e6, 0.0, 0.0], np.tile([1.0, 0.0, 0.0], (n, 1)))  # away from the pot
    assert not far.hit.any() and np.all(np.isinf(far.t)) and np.all(far.face == -1)
    again = teapot.intersect(o, d)
    assert np.array_equal(again.t, kept)
