"""aloa.paths: SPEC §5 closed forms and exact derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aloa

START = np.array([0.1, -0.2, 1.0])


def test_circle_matches_spec_closed_form():
    path = aloa.paths.circle(radius=0.2, tilt=math.pi / 6, duration=10.0)
    assert path.kind == "circle" and path.duration == 10.0
    for t in (0.0, 1.3, 5.0, 8.8, 10.0, 12.0):
        phi = 2 * math.pi * math.sin(math.pi * min(t, 10.0) / 20.0) ** 2
        u, v = 0.2 * math.cos(phi) - 0.2, 0.2 * math.sin(phi)
        r, _, _ = path.evaluate(t, START)
        tau = math.pi / 6
        np.testing.assert_allclose(
            r, START + np.array([u, v * math.cos(tau), v * math.sin(tau)]), atol=1e-14
        )


@pytest.mark.parametrize(
    "path",
    [
        aloa.paths.circle(),
        aloa.paths.tricuspid(a=0.05),
        aloa.paths.rhodonea(a=0.06, k=2),
        aloa.paths.waypoints([[0.1, 0, 0], [0.1, 0.1, 0.05], [0, 0.1, 0]], duration=4.0),
    ],
    ids=lambda p: p.kind,
)
def test_derivatives_match_central_differences(path):
    h = 1e-5
    for t in np.linspace(0.3, path.duration - 0.3, 7):
        _, dr, ddr = path.evaluate(t, START)
        rp, drp, _ = path.evaluate(t + h, START)
        rm, drm, _ = path.evaluate(t - h, START)
        np.testing.assert_allclose(dr, (rp - rm) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(ddr, (drp - drm) / (2 * h), atol=1e-7)


@pytest.mark.parametrize("name", aloa.paths.NAMES)
def test_paper_paths_start_and_end_at_rest_at_the_start_point(name):
    path = aloa.paths.named(name)
    for t in (0.0, path.duration):
        r, dr, ddr = path.evaluate(t, START)
        np.testing.assert_allclose(r, START, atol=1e-12)
        np.testing.assert_allclose(dr, 0.0, atol=1e-12)
    r, dr, ddr = path.sample(np.linspace(0, 10, 11), START)
    assert r.shape == dr.shape == ddr.shape == (11, 3)


def test_waypoints_pass_through_their_points():
    pts = np.array([[0.1, 0.0, 0.0], [0.1, 0.1, 0.0]])
    path = aloa.paths.waypoints(pts, duration=2.0)
    r, _, _ = path.evaluate(2.0, START)
    np.testing.assert_allclose(r, START + pts[-1], atol=1e-12)
    assert "waypoints" in repr(path)


def _rot(axis, angle):
    """Rodrigues' formula, independent of aloa's own rotation code."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _log(r):
    """Rotation vector of a rotation matrix (angles below pi - 1e-3)."""
    angle = math.acos(np.clip((np.trace(r) - 1) / 2, -1, 1))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return w * angle / (2 * math.sin(angle))


def test_circle_about_a_centre_in_any_plane():
    normal = np.array([0.3, 0.9, -0.2])
    normal /= np.linalg.norm(normal)
    center = np.cross(normal, [1.0, 0.0, 0.0])
    center *= 0.07 / np.linalg.norm(center)
    path = aloa.Path.circle(center=center, normal=normal * 2, duration=4.0)
    assert path.kind == "circle" and path.duration == 4.0
    r, _, _ = path.sample(np.linspace(0, 4, 101), START)
    assert np.allclose(np.linalg.norm(r - START - center, axis=1), 0.07, atol=1e-14)
    assert np.allclose((r - START - center) @ normal, 0.0, atol=1e-14)
    np.testing.assert_allclose(r[-1], START, atol=1e-14)
    # The default centre is a radius along -x, as the paper's circle.
    flat = aloa.Path.circle(radius=0.1, normal=[0, 0, 1], duration=2.0)
    np.testing.assert_allclose(
        flat.evaluate(1.0, START)[0], START + np.array([-0.2, 0, 0]), atol=1e-14
    )
    # With the paper's normal and centre it is the paper's circle.
    tau = math.pi / 6
    same = aloa.Path.circle(center=[-0.2, 0, 0], normal=[0, -math.sin(tau), math.cos(tau)])
    for t in (1.0, 4.4, 9.0):
        np.testing.assert_allclose(
            same.evaluate(t, START)[1], aloa.paths.circle().evaluate(t, START)[1], atol=1e-15
        )


@pytest.mark.parametrize(
    "kwargs",
    [
        {"center": [0.1, 0, 0.01], "normal": [0, 0, 1]},
        {"center": [0, 0, 0], "normal": [0, 0, 1]},
        {"center": [0.1, 0, 0], "normal": [0, 0, 0]},
        {"center": [0.1, 0, 0], "radius": 0.2},
        {"normal": [0, 0, 1], "tilt": 0.3},
        {"center": [math.nan, 0, 0]},
    ],
)
def test_circle_refuses_bad_centres_and_planes(kwargs):
    with pytest.raises(ValueError):
        aloa.Path.circle(**kwargs)


def test_moves_line_and_hold_reach_their_points_at_their_times():
    pts = [[0.1, 0, 0], [0.1, 0, 0], [0.1, 0.2, -0.05], [0, 0, 0]]
    path = aloa.paths.moves(pts, [1.0, 0.5, 2.0, 1.5])
    assert path.kind == "moves" and path.duration == 5.0
    for p, t in zip(pts, (1.0, 1.5, 3.5, 5.0), strict=True):
        r, dr, ddr = path.evaluate(t, START)
        np.testing.assert_allclose(r, START + p, atol=1e-15)
        assert np.abs(dr).max() < 1e-15 and np.abs(ddr).max() < 1e-15
    line = aloa.paths.line([0, 0, -0.2], 2.0)
    r, dr, _ = line.evaluate(1.0, START)
    np.testing.assert_allclose(r, START + np.array([0, 0, -0.1]), atol=1e-15)
    assert dr[2] == pytest.approx(-15 * 0.2 / 16, abs=1e-15)
    hold = aloa.paths.hold(3.0)
    r, dr, ddr = hold.sample(np.linspace(0, 3, 7), START)
    assert (r == START).all() and not dr.any() and not ddr.any()
    for bad in ([1.0], [1.0, 1.0, 1.0, -1.0], [1.0, 1.0, 1.0, math.inf]):
        with pytest.raises(ValueError):
            aloa.paths.moves(pts, bad)
    with pytest.raises(ValueError, match=r"Path\.moves"):
        aloa.paths.waypoints(pts[2:], [1.0, 2.0])


def test_orientation_slerps_between_waypoint_orientations_with_exact_rates():
    start_r = _rot([0.2, -0.3, 1.0], 0.7)
    keys = np.array([_rot([1, 0, 0], math.pi - 0.01), _rot([0, 1, 1], 1.2)])
    path = aloa.paths.moves([[0.1, 0, 0], [0, 0.1, 0]], [2.0, 3.0], orientations=keys)
    assert path.orientation_kind == "keys"
    for key, t in zip(keys, (2.0, 5.0), strict=True):
        r, w, dw = path.orientation(t, start_r)
        np.testing.assert_allclose(r, key, atol=1e-13)
        assert not w.any() and not dw.any()
    r0, _, _ = path.orientation(0.0, start_r)
    np.testing.assert_allclose(r0, start_r, atol=1e-14)
    # Halfway through the first move the tip has turned half of the shortest rotation.
    mid, _, _ = path.orientation(1.0, start_r)
    np.testing.assert_allclose(_log(mid @ start_r.T), _log(keys[0] @ start_r.T) / 2, atol=1e-12)
    h = 1e-5
    for t in (0.4, 1.3, 2.7, 4.1):
        _, w, dw = path.orientation(t, start_r)
        rp, wp, _ = path.orientation(t + h, start_r)
        rm, wm, _ = path.orientation(t - h, start_r)
        np.testing.assert_allclose(w, _log(rp @ rm.T) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(dw, (wp - wm) / (2 * h), atol=1e-6)
    # Plain paths hold the start; a constant orientation ignores it.
    r, w, _ = aloa.paths.circle().orientation(3.0, start_r)
    np.testing.assert_allclose(r, start_r, atol=1e-15)
    assert not w.any()
    down = np.diag([1.0, -1.0, -1.0])
    fixed = aloa.paths.circle().with_orientation(down)
    assert fixed.orientation_kind == "constant"
    np.testing.assert_allclose(fixed.orientation(3.0, start_r)[0], down, atol=1e-15)
    # Keys in time on any path; a spline's orientations are met as it passes its points.
    timed = aloa.paths.circle().with_orientations([4.0, 8.0], keys)
    np.testing.assert_allclose(timed.orientation(8.0, start_r)[0], keys[1], atol=1e-13)
    spline = aloa.paths.waypoints([[0.1, 0, 0], [0.1, 0.1, 0]], 4.0, orientations=keys)
    np.testing.assert_allclose(spline.orientation(4.0, start_r)[0], keys[1], atol=1e-13)
    line = aloa.paths.line([0, 0, 0.1], 2.0, orientation=down)
    np.testing.assert_allclose(line.orientation(2.0)[0], down, atol=1e-13)


@pytest.mark.parametrize(
    "orientations",
    [
        np.eye(3)[None].repeat(2, 0) * 2,
        -np.eye(3)[None].repeat(2, 0),
        np.full((2, 3, 3), math.nan),
        np.eye(3),
    ],
    ids=["not-orthonormal", "reflection", "nan", "wrong-shape"],
)
def test_orientations_refuse_what_is_not_a_rotation(orientations):
    with pytest.raises(ValueError, match="orientations"):
        aloa.paths.moves([[0.1, 0, 0], [0, 0.1, 0]], [1.0, 1.0], orientations=orientations)
