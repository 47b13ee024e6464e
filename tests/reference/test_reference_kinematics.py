"""Checks of the Python reference itself: SPEC section 3 test vectors, finite differences,
brute-force closest points, and that the committed CSVs are not stale."""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import aloa_reference as ref

ASSETS = pathlib.Path(__file__).resolve().parents[2] / "assets" / "reference"

Q1 = np.array([0.3, -0.5, 0.7, 1.2, -0.4, 0.9, -1.1, 0.6])
DQ_TEST = np.array([0.1, -0.2, 0.3, 0.1, -0.1, 0.2, 0.3, -0.2])

VECTORS = {
    "q0": (
        ref.Q0,
        {
            "shoulder": (0.0, 0.0, 0.0),
            "elbow": (-0.318198, 0.0, 0.318198),
            "wrist": (0.035355, 0.0, 0.671751),
            "joint8": (0.035355, 0.0, 0.951751),
            "tip": (0.176777, 0.0, 1.093173),
        },
        (-0.160503, 0.022975, -0.122739),
    ),
    "q1": (
        Q1,
        {
            "shoulder": (0.0, 0.0, 0.0),
            "elbow": (-0.206106, -0.063756, 0.394912),
            "wrist": (-0.078981, 0.289822, 0.724794),
            "joint8": (0.149950, 0.451013, 0.727610),
            "tip": (0.220416, 0.637860, 0.716525),
        },
        (0.022844, -0.108027, -0.061120),
    ),
}

# The vectors are printed with 6 decimals: allow the rounding on top of 1e-6.
VEC_TOL = 1e-6 + 5e-7


@pytest.mark.parametrize("name", list(VECTORS))
def test_chain_points_match_spec_vectors(name):
    q, points, _ = VECTORS[name]
    got = ref.chain_points(q)
    for key, want in points.items():
        np.testing.assert_allclose(got[key], want, atol=VEC_TOL, rtol=0, err_msg=key)


def test_tip_jacobian_first_row_matches_spec_vector():
    want = [0.0, 1.093173, 0.0, 0.774975, 0.0, 0.421421, 0.0, -0.141421]
    np.testing.assert_allclose(ref.tip_jacobian(ref.Q0)[0], want, atol=VEC_TOL, rtol=0)


@pytest.mark.parametrize("name", list(VECTORS))
def test_tip_jdot_dq_matches_spec_vectors(name):
    q, _, want = VECTORS[name]
    np.testing.assert_allclose(ref.tip_jdot_dq(q, DQ_TEST), want, atol=VEC_TOL, rtol=0)


def _fixed_point_fn(q_ref, link, s):
    """World position, as a function of q, of the point at parameter s on `link` at q_ref,
    held fixed in the link's frame."""
    start, end, last = ref.LINKS[link]
    o, _ = ref.origins_axes(q_ref)
    p = o[start] + s * (o[end] - o[start])
    t_last = ref.frames(q_ref)[last]
    local = np.linalg.solve(t_last, np.r_[p, 1.0])

    def fn(q):
        return (ref.frames(q)[last] @ local)[:3]

    return p, last, fn


def _central(fn, q, direction, h):
    return (fn(q + h * direction) - fn(q - h * direction)) / (2 * h)


@pytest.mark.parametrize("q", [ref.Q0, Q1], ids=["q0", "q1"])
def test_tip_jacobian_matches_finite_differences(q):
    jac = ref.tip_jacobian(q)
    for i in range(ref.N_JOINTS):
        col = _central(ref.tip, q, np.eye(ref.N_JOINTS)[i], 1e-6)
        np.testing.assert_allclose(jac[:, i], col, atol=1e-8, rtol=0)


@pytest.mark.parametrize("link", range(4))
@pytest.mark.parametrize("s", [0.0, 0.37, 1.0])
def test_point_jacobian_matches_finite_differences(link, s):
    p, last, fn = _fixed_point_fn(Q1, link, s)
    jac = ref.point_jacobian(Q1, p, last)
    for i in range(ref.N_JOINTS):
        col = _central(fn, Q1, np.eye(ref.N_JOINTS)[i], 1e-6)
        np.testing.assert_allclose(jac[:, i], col, atol=1e-8, rtol=0)


@pytest.mark.parametrize("link", range(4))
def test_point_jdot_dq_matches_finite_differences(link):
    # Along q(t) = q + t dq (ddq = 0) the point's acceleration is d/dt (J(q(t)) dq).
    p, last, fn = _fixed_point_fn(Q1, link, 0.6)
    got = ref.point_jdot_dq(Q1, DQ_TEST, p, last)

    def vel(q):
        return ref.point_jacobian(q, fn(q), last) @ DQ_TEST

    want = _central(vel, Q1, DQ_TEST, 1e-6)
    np.testing.assert_allclose(got, want, atol=1e-8, rtol=0)


@pytest.mark.parametrize("q", [ref.Q0, Q1], ids=["q0", "q1"])
def test_tip_jdot_dq_matches_finite_differences(q):
    def vel(qq):
        return ref.tip_jacobian(qq) @ DQ_TEST

    want = _central(vel, q, DQ_TEST, 1e-6)
    np.testing.assert_allclose(ref.tip_jdot_dq(q, DQ_TEST), want, atol=1e-8, rtol=0)


def _brute_segment_segment(p0, p1, q0, q1, n=401):
    s = np.linspace(0, 1, n)
    a = p0 + s[:, None] * (p1 - p0)
    b = q0 + s[:, None] * (q1 - q0)
    return np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)).min()


def test_segment_segment_matches_brute_force():
    rng = np.random.default_rng(7)
    for _ in range(200):
        p0, p1, q0, q1 = rng.normal(size=(4, 3))
        dist, cp, cq = ref.closest_points_segment_segment(p0, p1, q0, q1)
        assert dist == pytest.approx(np.linalg.norm(cp - cq), abs=1e-15)
        assert dist <= _brute_segment_segment(p0, p1, q0, q1) + 1e-14
        assert dist >= _brute_segment_segment(p0, p1, q0, q1) - 1e-2


@pytest.mark.parametrize(
    "segs, want",
    [
        # parallel, overlapping
        (((0, 0, 0), (1, 0, 0), (0.5, 0.3, 0), (2, 0.3, 0)), 0.3),
        # parallel, disjoint along the line
        (((0, 0, 0), (1, 0, 0), (2, 0.3, 0), (3, 0.3, 0)), math.hypot(1, 0.3)),
        # collinear, disjoint
        (((0, 0, 0), (1, 0, 0), (1.5, 0, 0), (3, 0, 0)), 0.5),
        # zero-length first segment
        (((0.5, 1, 0), (0.5, 1, 0), (0, 0, 0), (1, 0, 0)), 1.0),
        # both zero-length
        (((0, 0, 0), (0, 0, 0), (0, 0, 2), (0, 0, 2)), 2.0),
        # skew, interior closest points
        (((-1, 0, 0), (1, 0, 0), (0, -1, 0.4), (0, 1, 0.4)), 0.4),
    ],
)
def test_segment_segment_degenerate_cases(segs, want):
    p0, p1, q0, q1 = (np.array(x, dtype=float) for x in segs)
    dist, cp, cq = ref.closest_points_segment_segment(p0, p1, q0, q1)
    assert dist == pytest.approx(want, abs=1e-12)
    assert np.linalg.norm(cp - cq) == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("shape", list(ref.SHAPES))
def test_path_derivatives_match_finite_differences(shape):
    path = ref.Path(shape, ref.tip(ref.Q0))
    h = 1e-5
    for t in (0.0 + h, 1.3, 3.9, 5.0, 8.7):
        _, dr, ddr = path.eval(t)
        rp, drp, _ = path.eval(t + h)
        rm, drm, _ = path.eval(t - h)
        np.testing.assert_allclose(dr, (rp - rm) / (2 * h), atol=1e-9)
        np.testing.assert_allclose(ddr, (drp - drm) / (2 * h), atol=1e-9)
    r0, dr0, _ = path.eval(0.0)
    np.testing.assert_allclose(r0, ref.tip(ref.Q0), atol=1e-15)
    np.testing.assert_allclose(dr0, 0.0, atol=1e-15)
    np.testing.assert_allclose(path.eval(10.0)[0], ref.tip(ref.Q0), atol=1e-12)


def test_committed_csv_matches_fresh_prefix():
    rows = 100
    committed = ref.read_csv(ASSETS / "fig3.csv")
    assert committed.shape == (1001, 27)
    with open(ASSETS / "fig3.csv") as f:
        assert f.readline().strip() == ref.CSV_HEADER
    fresh = ref.simulate(ref.SCENARIOS["fig3"], 0.01, max_rows=rows)
    assert all(s == "Solved" for s in fresh.status)
    np.testing.assert_allclose(committed[:rows], fresh.rows, atol=1e-9, rtol=0)


def test_qp_solution_satisfies_kkt_by_active_set_resolve():
    # Re-solve sampled ALOA steps of the committed fig9 run in closed form on the active set
    # Clarabel reports: x = M^T (M M^T)^-1 c must reproduce x, be feasible, have duals >= 0.
    rows = ref.read_csv(ASSETS / "fig9.csv")
    path = ref.Path("rhodonea", ref.tip(ref.Q0))
    obstacles = [ref.PointObstacle()]
    n_bound_active = 0
    for row in rows[::20]:
        t, q, dq = row[0], row[1:9], row[9:17]
        jac, d = ref.tracking_rhs(q, dq, *path.eval(t))
        a_in, b_in, _ = ref.obstacle_rows(q, dq, obstacles)
        lo, up = ref.bounds(q, dq)
        x, info = ref.solve_qp(jac, d, a_in, b_in, lo, up)
        assert info.status == "Solved"
        np.testing.assert_allclose(x, row[17:25], atol=1e-12, rtol=0)
        g = np.vstack([a_in, np.eye(8), -np.eye(8)])
        h = np.concatenate([b_in, up, -lo])
        act = np.abs(g @ x - h) < 1e-7
        n_bound_active += int(act.any())
        # The upper arm and the forearm can share the elbow as critical point: their rows
        # are then identical; keep one so the active set has full rank.
        keep = []
        for k in np.flatnonzero(act):
            if all(
                np.abs(g[k] - g[j]).max() > 1e-12 or abs(h[k] - h[j]) > 1e-12
                for j in keep
            ):
                keep.append(k)
        m = np.vstack([jac, g[keep]])
        lam = np.linalg.solve(m @ m.T, np.concatenate([d, h[keep]]))
        x_exact = m.T @ lam
        np.testing.assert_allclose(x, x_exact, atol=1e-8, rtol=0)
        assert np.all(g @ x_exact - h <= 1e-12)
        assert np.all(-lam[3:] >= -1e-9)
    assert n_bound_active > 0
