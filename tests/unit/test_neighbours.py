"""Cell-list neighbour search against an O(N^2) NumPy brute force (exact comparison)."""
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphframe.neighbours import cell_list
from sphframe.neighbours.cell_list import build_neighbour_list, pair_count

METHODS = ("auto", "dense", "sorted")


def brute_force(x, cutoff, lo, hi, periodic, half=False):
    """Reference: same distance formula as the cell list, all N^2 pairs (``half``: only j > i)."""
    x = np.asarray(x, dtype=np.float64)
    n, dim = x.shape
    r2 = np.zeros((n, n))
    with np.errstate(over="ignore", invalid="ignore"):  # far outliers: d * d -> inf
        for k in range(dim):
            d = x[:, None, k] - x[None, :, k]
            if periodic[k]:
                length = hi[k] - lo[k]
                d = d - length * np.rint(d / length)
            r2 = r2 + d * d
    mask = r2 < cutoff * cutoff
    np.fill_diagonal(mask, False)
    if half:
        mask &= np.arange(n)[None, :] > np.arange(n)[:, None]
    start = np.zeros(n + 1, np.int64)
    np.cumsum(mask.sum(axis=1), out=start[1:])
    idx = np.nonzero(mask)[1].astype(np.int64)  # row-major: ascending j within every row i
    return start, idx


def check(x, cutoff, lo, hi, periodic, methods=METHODS, halves=(False,)):
    """Every method equals the brute force exactly (full lists, and half ones where ``halves``
    has True); returns the (start, idx) of "auto"."""
    x = np.asarray(x, dtype=np.float64)
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    periodic = np.asarray(periodic, dtype=bool)
    out = None
    for half in halves:
        ref_start, ref_idx = brute_force(x, cutoff, lo, hi, periodic, half)
        for method in methods:
            start, idx = build_neighbour_list(x, cutoff, lo, hi, periodic, method=method, half=half)
            assert start.dtype == np.int64 and idx.dtype == np.int32, method
            assert start.shape == (x.shape[0] + 1,), method
            np.testing.assert_array_equal(start, ref_start, err_msg=f"{method} half={half}")
            np.testing.assert_array_equal(idx, ref_idx, err_msg=f"{method} half={half}")
            if out is None:
                out = (start, idx)
    return out


def neighbours(start, idx, i):
    return list(idx[start[i]:start[i + 1]])


def masks(dim):
    return [np.array(m) for m in itertools.product([False, True], repeat=dim)]


LO3 = np.array([-1.0, 0.5, 2.0])
HI3 = np.array([0.0, 1.8, 2.75])  # L = 1.0, 1.3 (rounded), 0.75


# ------------------------------------------------------------------ random clouds
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("cutoff", [0.05, 0.13, 0.3, 0.37])
def test_random_clouds_all_periodic_masks(dim, cutoff):
    rng = np.random.default_rng(1000 * dim + int(cutoff * 100))
    n = {1: 120, 2: 300, 3: 400}[dim]
    lo, hi = LO3[:dim], HI3[:dim]
    x = lo + (hi - lo) * rng.random((n, dim))
    for periodic in masks(dim):
        check(x, cutoff, lo, hi, periodic)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_cloud_outside_box_on_open_axes(dim):
    # On non-periodic axes lo/hi are ignored: particles may be anywhere.
    rng = np.random.default_rng(7 + dim)
    x = rng.normal(scale=3.0, size=(250, dim)) + 40.0
    lo, hi = np.zeros(dim), np.ones(dim)
    check(x, 0.6, lo, hi, np.zeros(dim, bool))


# ------------------------------------------------------------------ periodic wrap-around
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_periodic_wrap_around(dim):
    lo, hi = LO3[:dim], HI3[:dim]
    cutoff = 0.1
    for k in range(dim):
        x = np.tile((lo + hi) / 2, (2, 1))
        x[0, k] = lo[k] + 0.02
        x[1, k] = hi[k] - 0.03  # minimum-image distance 0.05 < cutoff
        per = np.zeros(dim, bool)
        per[k] = True
        start, idx = check(x, cutoff, lo, hi, per)
        assert neighbours(start, idx, 0) == [1] and neighbours(start, idx, 1) == [0]
        start, idx = check(x, cutoff, lo, hi, np.zeros(dim, bool))
        assert pair_count(start) == 0
    # corner to corner through every periodic axis at once
    x = np.array([lo + 0.02, hi - 0.02])
    start, idx = check(x, cutoff, lo, hi, np.ones(dim, bool))
    assert neighbours(start, idx, 0) == [1]


# ------------------------------------------------------------------ empty cells, one cell
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_clustered_cloud_with_gaps(dim):
    rng = np.random.default_rng(11 + dim)
    centres = rng.random((4, dim)) * 8.0
    x = np.concatenate([c + 0.3 * rng.random((60, dim)) for c in centres])
    lo, hi = np.zeros(dim), np.full(dim, 8.5)
    for periodic in masks(dim):
        check(x, 0.2, lo, hi, periodic)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("n", [40, 100])  # 99 neighbours: past the insertion-sort limit
def test_all_particles_in_one_cell(dim, n):
    rng = np.random.default_rng(21 + dim)
    x = rng.random((n, dim))
    start, idx = check(x, 5.0, np.zeros(dim), np.ones(dim), np.zeros(dim, bool))
    assert pair_count(start) == n * (n - 1)
    for i in range(n):
        assert neighbours(start, idx, i) == [j for j in range(n) if j != i]


def test_coincident_particles():
    x = np.zeros((5, 2))
    start, idx = check(x, 0.1, np.zeros(2), np.ones(2), np.array([True, False]))
    assert pair_count(start) == 20


# ------------------------------------------------------------------ exact boundaries
def lattice(n_per_axis, spacing, origin):
    axes = [o + spacing * np.arange(m) for o, m in zip(origin, n_per_axis)]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_lattice_spacing_equal_to_cutoff_has_no_neighbours(dim):
    # spacing == cutoff exactly (0.25 is exactly representable): distance == cutoff is excluded
    lo = np.full(dim, -0.5)
    x = lattice([8] * dim, 0.25, lo)  # covers [lo, lo + 2) = the periodic box exactly
    hi = lo + 2.0
    for periodic in masks(dim):
        start, idx = check(x, 0.25, lo, hi, periodic)
        assert pair_count(start) == 0


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_lattice_on_cell_boundaries(dim):
    # particles on multiples of the cut-off and of the periodic cell side (the faces of an
    # unshifted grid; the shifted faces are hit in the round-off tests below) and at lo
    lo = np.zeros(dim)
    hi = np.full(dim, 1.0)
    x = lattice([8] * dim, 0.125, lo)
    for periodic in masks(dim):
        start, idx = check(x, 0.25, lo, hi, periodic)
        if dim == 1:
            # neighbours at +-0.125 only (0.25 excluded); end points lose one unless periodic
            expected = 2 * 8 if periodic[0] else 2 * 7
            assert pair_count(start) == expected


def test_1d_periodic_lattice_counts():
    x = np.array([[0.0], [0.25], [0.5], [0.75]])
    lo, hi = np.array([0.0]), np.array([1.0])
    start, idx = check(x, 0.3125, lo, hi, [True])  # spacing 0.25 < cutoff: two each, wrapped
    assert neighbours(start, idx, 0) == [1, 3]
    assert neighbours(start, idx, 3) == [0, 2]
    start, idx = check(x, 0.25, lo, hi, [True])
    assert pair_count(start) == 0
    start, idx = check(x, 0.3125, lo, hi, [False])
    assert neighbours(start, idx, 0) == [1]


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_x_equal_hi_is_lo(dim):
    lo, hi = LO3[:dim], HI3[:dim]
    rng = np.random.default_rng(31 + dim)
    x = lo + (hi - lo) * rng.random((150, dim))
    x[:10] = lo  # exactly at lo
    for k in range(dim):
        x[10 + k, k] = hi[k]  # exactly at hi
        x[20 + k, k] = lo[k]
        x[30 + k, k] = np.nextafter(hi[k], -np.inf)  # just below hi
    per = np.ones(dim, bool)
    start, idx = check(x, 0.15, lo, hi, per)
    wrapped = x.copy()
    for k in range(dim):
        wrapped[10 + k, k] = lo[k]
    start2, idx2 = check(wrapped, 0.15, lo, hi, per)
    np.testing.assert_array_equal(start, start2)
    np.testing.assert_array_equal(idx, idx2)
    # a particle at hi and one at lo coincide under the periodic image
    y = np.array([lo, lo]).copy()
    y[1, 0] = hi[0]
    s, i = check(y, 0.15, lo, hi, per)
    assert neighbours(s, i, 0) == [1]


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_round_off_slightly_outside_periodic_box(dim):
    lo, hi = LO3[:dim], HI3[:dim]
    rng = np.random.default_rng(41 + dim)
    x = lo + (hi - lo) * rng.random((150, dim))
    for k in range(dim):
        x[k, k] = np.nextafter(lo[k], -np.inf)
        x[10 + k, k] = np.nextafter(hi[k], np.inf)
        x[20 + k, k] = lo[k] - 1e-13
        x[30 + k, k] = hi[k] + 1e-13
    for periodic in masks(dim):
        check(x, 0.15, lo, hi, periodic)


# ------------------------------------------------------------------ few periodic cells
@pytest.mark.parametrize("ratio", [2.0, 2.5, 3.0, 3.5, 4.0])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_periodic_axis_with_few_cells(dim, ratio):
    cutoff = 0.25
    lo = np.zeros(dim)
    hi = np.full(dim, ratio * cutoff)
    rng = np.random.default_rng(int(51 * ratio) + dim)
    x = lo + (hi - lo) * rng.random(({1: 40, 2: 150, 3: 300}[dim], dim))
    for periodic in masks(dim):
        check(x, cutoff, lo, hi, periodic)


def test_periodic_two_cells_no_duplicates():
    # L = 2 cutoff: two cells, offsets -1 and +1 are the same cell -- no pair twice
    x = np.array([[0.1], [0.35], [0.9]])
    start, idx = check(x, 0.5, [0.0], [1.0], [True])
    assert neighbours(start, idx, 0) == [1, 2]
    assert neighbours(start, idx, 1) == [0, 2]
    assert neighbours(start, idx, 2) == [0, 1]


# ------------------------------------------------------------------ errors
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_periodic_axis_shorter_than_twice_cutoff(dim):
    lo, hi = np.zeros(dim), np.ones(dim)
    x = np.full((3, dim), 0.5)
    per = np.zeros(dim, bool)
    per[dim - 1] = True
    with pytest.raises(ValueError, match=rf"periodic axis {dim - 1} has length 1.0, which must "
                                         r"be at least twice the neighbour cut-off 0.6"):
        build_neighbour_list(x, 0.6, lo, hi, per)
    build_neighbour_list(x, 0.5, lo, hi, per)  # L == 2 cutoff is allowed
    per[:] = False
    build_neighbour_list(x, 0.6, lo, hi, per)  # only periodic axes are constrained


def test_argument_errors():
    x = np.zeros((3, 2))
    lo, hi, per = np.zeros(2), np.ones(2), np.zeros(2, bool)
    with pytest.raises(ValueError, match="shape"):
        build_neighbour_list(np.zeros((3, 4)), 0.1, np.zeros(4), np.ones(4), np.zeros(4, bool))
    with pytest.raises(ValueError, match="shape"):
        build_neighbour_list(np.zeros(3), 0.1, lo, hi, per)
    with pytest.raises(ValueError, match="periodic must have shape"):
        build_neighbour_list(x, 0.1, lo, hi, np.zeros(3, bool))
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="cut-off"):
            build_neighbour_list(x, bad, lo, hi, per)
    with pytest.raises(ValueError, match="method"):
        build_neighbour_list(x, 0.1, lo, hi, per, method="octree")
    y = x.copy()
    y[1, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        build_neighbour_list(y, 0.1, lo, hi, per)
    y[1, 1] = 1e15  # 1e16 cells: forcing the dense grid is refused, "auto" is fine
    with pytest.raises(ValueError, match="method='dense'"):
        build_neighbour_list(y, 0.1, lo, hi, per, method="dense")
    build_neighbour_list(y, 0.1, lo, hi, per)


# ------------------------------------------------------------------ sorted-key fallback
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_spread_out_cloud_uses_fallback(dim):
    # a few far-away particles: the dense grid would have ~1e12+ cells (and run out of memory),
    # so "auto" must take the sorted-key path; it equals the brute force and method="sorted".
    rng = np.random.default_rng(61 + dim)
    x = rng.random((200, dim))
    x[:5] = 1e12 * rng.random((5, dim))
    x[5] = x[4] + 0.01  # a far-away pair
    x[6] = -1e300  # an absurd outlier
    lo, hi = np.zeros(dim), np.ones(dim)
    for periodic in masks(dim)[:1]:
        check(x, 0.1, lo, hi, periodic, methods=("auto", "sorted"))
    if dim > 1:  # periodic on the compact axis, open on the spread ones
        x[:, 0] = rng.random(200)
        per = np.zeros(dim, bool)
        per[0] = True
        check(x, 0.1, lo, hi, per, methods=("auto", "sorted"))


@pytest.mark.parametrize("outlier", [1e12, -1e300, 1e300])
def test_far_outlier_does_not_merge_the_bulk_into_one_cell(outlier):
    # white-box, no timing: the cells of the bulk must stay cut-off sized (no O(N^2) search)
    rng = np.random.default_rng(121)
    x = rng.random((500, 2))
    x[0] = outlier
    lo, hi, per = np.zeros(2), np.ones(2), np.zeros(2, bool)
    status, lookup = cell_list._setup(x, 0.05, lo, hi, per, 0)
    coords, ext = lookup[1], lookup[2]
    assert len(np.unique(coords[1:], axis=0)) > 250  # ~300 of the ~441 bulk cells occupied
    assert np.count_nonzero(ext[1:]) == 0  # no search extension in the bulk either
    check(x, 0.05, lo, hi, per, methods=("auto", "sorted"))


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_sorted_path_with_huge_periodic_grid(dim):
    # periodic box of 1e4 cut-offs per axis but few particles: the sorted path (auto),
    # including clusters straddling the periodic faces
    cutoff = 1e-4
    lo, hi = np.zeros(dim), np.ones(dim)
    rng = np.random.default_rng(71 + dim)
    x = np.concatenate([rng.random((60, dim)),
                        (rng.random((40, dim)) - 0.5) * 3e-4 % 1.0,
                        0.5 + 3e-4 * rng.random((40, dim))])
    for periodic in masks(dim):
        check(x, cutoff, lo, hi, periodic, methods=("auto", "sorted"))


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_sorted_and_dense_identical_on_dense_clouds(dim):
    rng = np.random.default_rng(81 + dim)
    x = rng.random((2500, dim))  # above PARALLEL_MIN_PARTICLES: threaded passes
    lo, hi = np.zeros(dim), np.ones(dim)
    cutoff = {1: 0.002, 2: 0.03, 3: 0.1}[dim]
    for periodic in masks(dim):
        a = build_neighbour_list(x, cutoff, lo, hi, periodic, method="dense")
        b = build_neighbour_list(x, cutoff, lo, hi, periodic, method="sorted")
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])


# ------------------------------------------------------------------ threaded passes
# Small clouds run single-threaded (PARALLEL_MIN_PARTICLES); force the prange passes here.
@pytest.fixture
def threaded(monkeypatch):
    monkeypatch.setattr(cell_list, "PARALLEL_MIN_PARTICLES", 0)
    monkeypatch.setattr(cell_list, "ONE_PASS_ON_ONE_THREAD", False)  # the prange passes even on one thread


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_threaded_passes_match_brute_force(dim, threaded):
    rng = np.random.default_rng(101 + dim)
    lo, hi = LO3[:dim], HI3[:dim]
    x = lo + (hi - lo) * rng.random((600, dim))  # > _FILL_BLOCK: several blocks
    # full and half lists (the same passes; half: j > i only), every periodic mask on the dense grid
    # ("auto" here), the sorted keys on a periodic and an open box (fewer builds than every method on
    # every mask: on a loaded machine each threaded build waits at its barriers)
    both = (False, True)
    for periodic in masks(dim):
        check(x, 0.13, lo, hi, periodic, methods=("auto",), halves=both)
    check(x, 0.13, lo, hi, np.ones(dim, bool), methods=("sorted",), halves=both)
    check(lattice([8] * dim, 0.125, np.zeros(dim)), 0.25, np.zeros(dim), np.ones(dim),
          np.ones(dim, bool), methods=("auto",), halves=both)
    check(np.full((1, dim), 0.5), 0.1, np.zeros(dim), np.ones(dim), np.ones(dim, bool), methods=("auto",),
          halves=both)
    x[:5] = 1e9 * rng.random((5, dim))  # sorted-key path ("auto" takes it too)
    check(x, 0.13, lo, hi, np.zeros(dim, bool), methods=("auto", "sorted"), halves=both)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_one_pass_equals_two_passes(dim, monkeypatch):
    rng = np.random.default_rng(121 + dim)
    lo, hi = LO3[:dim], HI3[:dim]
    x = lo + (hi - lo) * rng.random((700, dim))
    x[:3] = lo + 1e-3 * rng.random((3, dim))  # a crowded corner: the scratch bound and idx growth
    for periodic, method, half in itertools.product(masks(dim), ("dense", "sorted"), (False, True)):
        a = build_neighbour_list(x, 0.13, lo, hi, periodic, method=method, half=half)
        monkeypatch.setattr(cell_list, "ONE_PASS_ON_ONE_THREAD", False)
        b = build_neighbour_list(x, 0.13, lo, hi, periodic, method=method, half=half)
        monkeypatch.setattr(cell_list, "ONE_PASS_ON_ONE_THREAD", True)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])


def test_large_cloud_matches_brute_force():
    assert cell_list.PARALLEL_MIN_PARTICLES <= 3000
    rng = np.random.default_rng(111)
    x = rng.random((3000, 2))
    check(x, 0.03, np.zeros(2), np.ones(2), np.array([True, False]))


# ------------------------------------------------------------------ N = 0, 1
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("n", [0, 1])
def test_empty_and_single(dim, n):
    x = np.full((n, dim), 0.5)
    for periodic in masks(dim):
        for method in METHODS:
            start, idx = build_neighbour_list(x, 0.1, np.zeros(dim), np.ones(dim), periodic,
                                              method=method)
            assert start.dtype == np.int64 and idx.dtype == np.int32
            np.testing.assert_array_equal(start, np.zeros(n + 1, np.int64))
            assert idx.shape == (0,)
            assert pair_count(start) == 0


def test_pair_count():
    x = np.array([[0.0], [0.1], [0.2], [5.0]])
    start, idx = check(x, 0.15, [0.0], [1.0], [False])
    assert pair_count(start) == len(idx) == 4
    assert pair_count(np.array([0])) == 0


def test_accepts_lists_and_other_dtypes():
    x = [[0.0, 0.0], [0.1, 0.0], [0.9, 0.0]]
    start, idx = build_neighbour_list(x, 0.15, [0, 0], [1, 1], [1, 0])
    np.testing.assert_array_equal(start, [0, 2, 3, 4])
    np.testing.assert_array_equal(idx, [1, 2, 0, 0])
    xf = np.asfortranarray(np.array(x, dtype=np.float32)[:, ::-1])[:, ::-1]
    start, idx = build_neighbour_list(xf, 0.15, [0, 0], [1, 1], [True, False])
    np.testing.assert_array_equal(start, [0, 2, 3, 4])


# ------------------------------------------------------------------ property test
@st.composite
def clouds(draw):
    dim = draw(st.integers(1, 3))
    n = draw(st.integers(0, 40))
    periodic = np.array(draw(st.lists(st.booleans(), min_size=dim, max_size=dim)))
    cutoff = draw(st.sampled_from([0.05, 0.1, 0.125, 0.2, 0.25, 0.3, 1 / 3, 0.5]))
    ratio = draw(st.sampled_from([2.0, 2.5, 3.0, 3.7, 4.0, 8.0]))
    lo = np.array(draw(st.lists(st.sampled_from([-1.0, 0.0, 0.3, 10.0]),
                                min_size=dim, max_size=dim)))
    hi = lo + ratio * cutoff
    while np.any(hi - lo < 2 * cutoff):  # keep L >= 2 cutoff despite rounding of lo + L
        hi = np.where(hi - lo < 2 * cutoff, np.nextafter(hi, np.inf), hi)
    grid = draw(st.booleans())  # snap to a lattice of cutoff / 4 to hit cell faces exactly
    unit = draw(st.lists(st.lists(st.floats(0.0, 1.0), min_size=dim, max_size=dim),
                         min_size=n, max_size=n))
    u = np.array(unit, dtype=np.float64).reshape(n, dim)
    spread = draw(st.sampled_from([1.0, 1.0, 3.0, 1e6]))  # open axes may reach far outside
    x = np.where(periodic, lo + u * (hi - lo), lo + spread * u * (hi - lo))
    if grid:
        q = cutoff / 4
        x = np.where(periodic, lo + np.floor((x - lo) / q) * q, np.floor(x / q) * q)
    methods = METHODS if spread < 10 else ("auto", "sorted")  # no forced dense grid of 1e18 cells
    return x, cutoff, lo, hi, periodic, methods


@settings(max_examples=50, deadline=None)
@given(clouds())
def test_property_matches_brute_force(cloud):
    x, cutoff, lo, hi, periodic, methods = cloud
    if x.shape[0] == 0:
        start, idx = build_neighbour_list(x, cutoff, lo, hi, periodic)
        assert start.shape == (1,) and idx.shape == (0,)
        return
    check(x, cutoff, lo, hi, periodic, methods)


# ------------------------------------------------------------------ round-off at cell faces
# A pair at distance just below the cut-off whose left particle sits within a few ulps of a
# cell face: round-off can put the two computed cells two apart, which the search must
# absorb.  White-box: the faces are placed as the module places them
# (cell = floor((x - base) / side + _GRID_SHIFT), base = lo on periodic axes, 0 otherwise).
def test_pairs_just_inside_cutoff_across_periodic_cell_faces():
    shift = cell_list._GRID_SHIFT
    rng = np.random.default_rng(92)
    for trial in range(100):
        cutoff = float(rng.choice([0.1, 0.3, 1 / 3, 0.7, 0.05, 0.2, 0.15]))
        ncell = int(rng.integers(4, 40))
        lo = np.array([float(rng.choice([-1.0, 0.0, 0.1, 3.7, -7.3]))])
        hi = lo + ncell * cutoff
        length = hi - lo
        side = length[0] / max(np.floor(length[0] / cutoff), 1.0)
        faces = lo[0] + (np.arange(ncell + 2) - shift) * side
        faces = faces[(faces > lo[0] + side) & (faces < hi[0] - 2 * side)]
        f = rng.choice(faces, (200, 1))
        a = f + rng.integers(-4, 5, (200, 1)) * np.spacing(np.abs(f) + np.abs(lo) + length)
        b = a + np.nextafter(cutoff, 0) - rng.integers(0, 4, (200, 1)) * np.spacing(cutoff)
        x = np.concatenate([lo[None, :], a, b])
        check(x, cutoff, lo, hi, [True])


def test_pairs_just_inside_cutoff_at_binade_boundaries():
    # open axis (cell side == cutoff): a is the largest float in cell m, b the largest float
    # with b - a < cutoff; just below a power of two of the cell index, the ulp of the index
    # doubles and b's computed cell can be m + 2.
    shift = cell_list._GRID_SHIFT
    k = np.arange(1.0, 45.0)
    m = np.concatenate([2 ** k - 1, -(2 ** k) - 1, 3 * 2 ** k - 1])
    for h in [0.1, 0.3, 1 / 3, 0.7, 0.05, 0.2, 0.15, 0.013, 1e-3, 2.5, 7.0]:
        a = (m + 1 - shift) * h
        for _ in range(64):
            a = np.where(np.floor(a / h + shift) > m, np.nextafter(a, -np.inf), a)
        for _ in range(64):
            up = np.nextafter(a, np.inf)
            a = np.where(np.floor(up / h + shift) <= m, up, a)
        b = a + h
        for _ in range(64):
            b = np.where(b - a < h, b, np.nextafter(b, -np.inf))
        x = np.concatenate([a, b])[:, None]
        check(x, h, [0.0], [1.0], [False], methods=("auto", "sorted"))  # 2**44 cells: sparse
        near = np.abs(x[:, 0]) < 1e3 * h
        check(x[near], h, [0.0], [1.0], [False])


# ------------------------------------------------------------------ lazy compilation of the fallback
_LAZY_PROBE = """
import numpy as np
from sphframe.neighbours import cell_list as cl
rng = np.random.default_rng(5)
x = rng.random((300, 2))
lo, hi, per = np.zeros(2), np.ones(2), np.zeros(2, bool)
cl.build_neighbour_list(x, 0.1, lo, hi, per)
dense = (len(cl._sorted_lookup.signatures), len(cl._dense_lookup.signatures),
         sorted(str(s[10]) for s in cl._one_pass.signatures))
x[0] = 1e12  # a far outlier: the dense grid is refused
cl.build_neighbour_list(x, 0.1, lo, hi, per)
print(dense, len(cl._sorted_lookup.signatures), sorted(str(s[10]) for s in cl._one_pass.signatures))
"""


def test_dense_runs_do_not_compile_the_sorted_fallback(tmp_path):
    # in a fresh process (this one has compiled both): a dense cloud compiles (or loads) only
    # the dense set-up and passes typed with skeys = None; the first spread-out cloud then adds
    # the sorted-key set-up and passes with an skeys array (module docstring, 2.)
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", _LAZY_PROBE], capture_output=True, text=True, env=env,
                         check=True).stdout.split("\n")[-2]
    assert out == "(0, 1, ['none']) 1 ['array(int64, 1d, C)', 'none']"


# ------------------------------------------------------------------ the buffer sort
def test_sort_small_sorts_runs_random_and_sorted_buffers():
    """``_sort_small`` (insertion sort up to 64, natural merge sort beyond) against np.sort, on
    buffers made of ascending runs (what the gather yields), random and sorted ones, with the
    entries past ``m`` left alone."""
    rng = np.random.default_rng(7)
    for t in range(300):
        m = int(rng.integers(0, 400))
        v = rng.permutation(10 ** 5)[:m]
        if t % 3 == 1:  # ascending runs, as from the visited cells
            cuts = np.sort(rng.integers(0, m + 1, size=int(rng.integers(1, 30))))
            v = np.concatenate([np.sort(p) for p in np.split(v, cuts)])
        elif t % 3 == 2:
            v = np.sort(v)
        a = np.full(m + 3, -7, np.int64)
        a[:m] = v
        cell_list._sort_small(a, m)
        np.testing.assert_array_equal(a[:m], np.sort(v))
        assert (a[m:] == -7).all()
