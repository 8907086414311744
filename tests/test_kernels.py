"""The batch kernels' own pieces: the neighbour search against a full sort, and the compiled pure helpers."""

import numpy as np
import pytest

from bob_interfaces import geometry
from bob_sim.engine import kernels, sea
from bob_target import policy


def distances(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The engine's table of squared distances (kernels.squared_distance for every pair)."""
    return np.array([[kernels.squared_distance(x, y, i, j) for j in range(len(x))] for i in range(len(x))])


def sorted_neighbours(x: np.ndarray, y: np.ndarray, i: int, k: int) -> list[int]:
    """The model's K_i by a full sort: the k others nearest to i, by (squared distance, index)."""
    d2 = [(x[j] - x[i]) * (x[j] - x[i]) + (y[j] - y[i]) * (y[j] - y[i]) for j in range(len(x))]
    return sorted((j for j in range(len(x)) if j != i), key=lambda j: (d2[j], j))[:k]


def positions(rng: np.random.Generator, n: int, grid: bool) -> tuple[np.ndarray, np.ndarray]:
    """Uniform positions, or positions on a coarse grid so that many distances tie exactly."""
    if grid:
        return rng.integers(-3, 4, n).astype(float), rng.integers(-3, 4, n).astype(float)
    return rng.uniform(-15, 15, n), rng.uniform(-15, 15, n)


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_neighbour_search_equals_a_full_sort_whatever_list_it_starts_from(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 40))
    x, y = positions(rng, n, grid)
    nbr_d2, listed, dist2 = np.empty(n), np.zeros(n, np.bool_), distances(x, y)
    for i in range(n):
        k = int(rng.integers(1, n))
        start = rng.permutation([j for j in range(n) if j != i])[:k]  # any k distinct others
        nbr = start.astype(np.int64)
        assert kernels.nearest_neighbours(i, dist2[i], k, nbr, nbr_d2, listed) == k
        assert nbr.tolist() == sorted_neighbours(x, y, i, k)
        assert nbr_d2[:k].tolist() == [(x[j] - x[i]) * (x[j] - x[i]) + (y[j] - y[i]) * (y[j] - y[i]) for j in nbr]
        assert not listed.any()


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(4))
def test_the_sea_selection_equals_a_full_sort_whatever_its_guess_and_list_before(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    x, y = positions(rng, 30, grid)
    heard = np.sort(rng.choice(np.arange(1, 30), size=rng.integers(1, 29), replace=False))  # agent 0 hears these
    d2_of = np.full(30, np.inf)
    d2_of[heard] = (x[heard] - x[0]) ** 2 + (y[heard] - y[0]) ** 2
    unheard = [j for j in range(1, 30) if j not in heard]
    for k in (1, 5, 14, 40):
        expected = sorted(heard, key=lambda j: (d2_of[j], j))[:k]
        kth = sorted(d2_of[heard])[min(k, len(heard)) - 1]
        befores = [[], expected, expected[::-1], list(rng.permutation(heard)[: k + 3]), unheard[:k] + expected[:2]]
        for before in befores:
            for bound in (0.0, kth / 2, kth, kth * 2, np.inf):
                nbr, nbr_d2, listed = np.zeros(30, np.int64), np.zeros(30), np.zeros(30, np.bool_)
                row = np.array(before + [0] * (30 - len(before)), np.int64)
                n = sea.nearest(
                    heard.astype(np.int64), len(heard), d2_of, k, row, len(before), nbr, nbr_d2, bound, listed
                )
                assert list(nbr[:n]) == expected, (k, bound, before)
                assert not listed.any()


def test_neighbour_search_follows_moving_agents_from_last_steps_list() -> None:
    """Kept from step to step, as the batch engine keeps it, the list stays the full sort's answer."""
    rng = np.random.default_rng(7)
    n, k = 30, 8
    x, y = positions(rng, n, False)
    lists = np.array([[j for j in range(n) if j != i][:k] for i in range(n)], dtype=np.int64)
    nbr_d2, listed = np.empty(k), np.zeros(n, np.bool_)
    entered = 0
    for _ in range(200):
        x += rng.normal(0, 0.3, n)
        y += rng.normal(0, 0.3, n)
        dist2 = distances(x, y)
        for i in range(n):
            before = set(lists[i].tolist())
            kernels.nearest_neighbours(i, dist2[i], k, lists[i], nbr_d2, listed)
            assert lists[i].tolist() == sorted_neighbours(x, y, i, k)
            entered += len(set(lists[i].tolist()) - before)
    assert entered > 100  # agents did come nearer than last step's k-th: the insertion path ran


def test_the_kernels_compile_the_pure_scalar_helpers_themselves() -> None:
    """Issue 8: scalar helpers are the plain functions compiled, not restatements of them."""
    assert kernels.power.py_func is geometry.power
    assert kernels.repulsion_strength.py_func is geometry.repulsion_strength
    assert kernels.cap_speed.py_func is geometry.cap_speed
    assert kernels.heading_velocity.py_func is policy.heading_velocity
    assert kernels.reflect.py_func is policy.reflect
    assert kernels.uniform_point.py_func is policy.uniform_point


@pytest.mark.parametrize("exponent", [6.0, 5.0, 5.5, 0.0])
def test_compiled_repulsion_equals_the_pure_sum_bit_for_bit(exponent: float) -> None:
    """The exponent 6 (compiled as a constant) and any other exponent give geometry.repulsion's bits."""
    rng = np.random.default_rng(3)
    src_x, src_y = rng.uniform(-3, 3, 20), rng.uniform(-3, 3, 20)
    index = rng.permutation(20)[:11].astype(np.int64)
    sources = [(src_x[j], src_y[j]) for j in index]
    expected = geometry.repulsion(0.25, -0.5, sources, 1.7, exponent, 1e-9)
    assert kernels.repulsion(0.25, -0.5, src_x, src_y, index, 11, 1.7, exponent, 1e-9) == expected
    dx, dy = 0.25 - src_x[index], -0.5 - src_y[index]
    d2 = dx * dx + dy * dy
    assert kernels.repulsion(0.25, -0.5, src_x, src_y, index, 11, 1.7, exponent, 1e-9, d2) == expected
