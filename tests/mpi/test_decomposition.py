"""The slab decomposition against brute force: balanced cuts, owners, ghosts within the halo width
(periodic wrap included), and the histogram refit that rebalancing uses (on MPI.COMM_SELF)."""
import numpy as np
import pytest

from sphframe.parallel.decomposition import Slabs, slab_axis


def _points(n=3000, seed=1):
    rng = np.random.default_rng(seed)
    x = rng.random((n, 2))
    x[:, 0] = x[:, 0] ** 2  # crowded near x = 0: equal-width slabs would be unbalanced
    return x


@pytest.mark.parametrize("size", [2, 3, 4, 7])
def test_exact_fit_balances_counts(size):
    x = _points()
    s = Slabs(size, 0, 0.0, 1.0, periodic=True)
    s.fit_exact(x)
    counts = np.bincount(s.owner(x), minlength=size)
    assert counts.sum() == len(x) and counts.max() - counts.min() <= 1


@pytest.mark.parametrize("periodic", [True, False])
def test_near_is_the_distance_to_the_slab(periodic):
    x = _points(2000, 2)
    s = Slabs(4, 0, 0.0, 1.0, periodic=periodic)
    s.fit_exact(x)
    e = s.edges()
    w = 0.07
    for q in range(4):
        a, b = e[q], e[q + 1]
        best = np.full(len(x), np.inf)
        for shift in ((-1.0, 0.0, 1.0) if periodic else (0.0,)):
            u = x[:, 0] + shift
            best = np.minimum(best, np.where(u < a, a - u, np.where(u > b, u - b, 0.0)))
        np.testing.assert_array_equal(s.near(x, q, w), best < w)
        assert np.all(s.near(x, q, w)[s.owner(x) == q])  # a rank's own particles are in reach
    if periodic:  # the first slab sees the particles just below the top of the box through the wrap
        top = np.array([[0.99, 0.5]])
        assert s.near(top, 0, 0.02)[0]


def test_periodic_owner_wraps():
    s = Slabs(2, 0, 0.0, 1.0, periodic=True)
    assert list(s.owner(np.array([[1.0, 0.0], [-0.25, 0.0], [0.25, 0.0], [1.75, 0.0]]))) == [0, 1, 0, 1]


def test_histogram_fit_rebalances():
    MPI = pytest.importorskip("mpi4py.MPI")
    x = _points(20000, 3)
    s = Slabs(4, 0, 0.0, 1.0, periodic=False)
    counts0 = np.bincount(s.owner(x), minlength=4)  # equal widths on crowded points: unbalanced
    assert counts0.max() > 1.5 * counts0.mean()
    s.fit_histogram(MPI.COMM_SELF, x)
    counts = np.bincount(s.owner(x), minlength=4)
    assert counts.max() < 1.02 * counts.mean()


def test_slab_axis_is_the_longest_extent():
    x = np.array([[0.0, 0.0], [0.5, 2.0]])
    assert slab_axis(x, [0, 0], [1, 1], [False, False]) == 1
    assert slab_axis(x, [0, 0], [3, 1], [True, False]) == 0
