"""Point clouds and the row cap from Python: distances against numpy brute force, new frames
through Scene.set_points and Controller.set_obstacle_points, the cap on the QP's rows, and
bad input refused by name."""

from __future__ import annotations

import numpy as np
import pytest

import aloa
from conftest import Q_SPEC


def point_segment_distances(a, b, pts):
    """Distance from each of pts (k, 3) to the segment a-b, written with numpy alone."""
    ab = b - a
    t = np.clip((pts - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - pts, axis=1)


def cloud(rng, n, centre=(0.0, 0.0, 0.6), spread=0.3):
    return np.asarray(centre) + rng.normal(size=(n, 3)) * spread


def test_cloud_distances_match_brute_force(pa10):
    rng = np.random.default_rng(0)
    pts = cloud(rng, 5000)
    radius = 0.01
    scene = aloa.Scene([aloa.PointCloud(pts, radius=radius)])
    obstacle = scene.obstacles[0]
    assert obstacle.kind == "points"
    np.testing.assert_array_equal(obstacle.shape()["points"], pts)
    assert obstacle.shape()["radius"] == radius
    for q in (pa10.q0, Q_SPEC):
        segments = pa10.link_segments(q)
        pairs = scene.distances(pa10, q)
        # One pair per link (the default): each link's nearest point.
        assert [p.link for p in pairs] == list(range(len(segments)))
        for pair in pairs:
            a, b = segments[pair.link]
            d = point_segment_distances(a, b, pts) - radius
            assert pair.point == int(np.argmin(d))
            assert pair.distance == pytest.approx(d.min(), abs=1e-12)
            np.testing.assert_allclose(pair.obstacle_point, pts[pair.point], atol=radius + 1e-12)
            np.testing.assert_allclose(
                pair.link_point - pair.obstacle_point, pair.distance * pair.normal, atol=1e-12
            )
        best = min((point_segment_distances(a, b, pts) - radius).min() for a, b in segments)
        assert scene.min_distance(pa10, q) == pytest.approx(best, abs=1e-12)


def test_new_frames_replace_the_points(pa10):
    rng = np.random.default_rng(1)
    scene = aloa.Scene(
        [aloa.Sphere([3, 0, 0], 0.1), aloa.PointCloud(cloud(rng, 100), capacity=1000)]
    )
    segments = pa10.link_segments(pa10.q0)
    for n in (0, 10, 800, 3000):
        pts = cloud(rng, n)
        scene.set_points(1, pts)
        assert scene.obstacles[1].shape()["points"].shape == (n, 3)
        want = min((point_segment_distances(a, b, pts).min() if n else np.inf) for a, b in segments)
        sphere = min(
            point_segment_distances(a, b, np.array([[3.0, 0, 0]]))[0] - 0.1 for a, b in segments
        )
        assert scene.min_distance(pa10, pa10.q0) == pytest.approx(min(want, sphere), abs=1e-12)


def test_a_pose_moves_the_cloud_frame(pa10):
    rng = np.random.default_rng(2)
    local = cloud(rng, 300, centre=(0, 0, 0), spread=0.05)
    pose = np.eye(4)
    pose[:3, 3] = [0.2, 0.1, 0.7]
    scene = aloa.Scene([aloa.PointCloud(local, pose=pose)])
    world = local + pose[:3, 3]
    segments = pa10.link_segments(pa10.q0)
    want = min(point_segment_distances(a, b, world).min() for a, b in segments)
    assert scene.min_distance(pa10, pa10.q0) == pytest.approx(want, abs=1e-12)


def test_controller_takes_new_frames_and_caps_its_rows(pa10):
    rng = np.random.default_rng(3)
    spheres = [aloa.Sphere(c, 0.01) for c in cloud(rng, 400, spread=0.5)]
    frame = cloud(rng, 2000, spread=0.4)
    scene = aloa.Scene([*spheres, aloa.PointCloud(frame, capacity=4000)])
    ctrl = aloa.Controller(pa10, scene, max_rows=3, pairs_per_cloud=2, cluster_radius=0.03)
    assert ctrl.settings["max_rows"] == 3 and ctrl.settings["pairs_per_cloud"] == 2
    q, dq = pa10.q0, np.zeros(8)
    tip = pa10.tip_position(q)
    zero = np.zeros(3)
    for k in range(5):
        ctrl.set_obstacle_points(len(spheres), cloud(rng, 1000 + 500 * k, spread=0.4))
        out = ctrl.step(q, dq, tip, zero, zero)
        assert out.active_pairs <= 3
        assert ctrl.last_qp()["n_ineq"] <= 3
    assert aloa.Controller(pa10, scene).settings["max_rows"] == 64


def test_bad_clouds_are_refused_by_name(pa10):
    with pytest.raises(ValueError, match="points"):
        aloa.Obstacle.points(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="points"):
        aloa.Obstacle.points([[0.0, np.nan, 0.0]])
    with pytest.raises(ValueError, match="radius"):
        aloa.Obstacle.points(np.zeros((1, 3)), radius=-1.0)
    scene = aloa.Scene([aloa.Sphere([0, 0, 0], 0.1), aloa.PointCloud(np.zeros((0, 3)))])
    assert scene.min_distance(pa10, pa10.q0) < np.inf  # the sphere; the empty cloud is never near
    with pytest.raises(ValueError, match="not a point cloud"):
        scene.set_points(0, np.zeros((1, 3)))
    with pytest.raises(IndexError):
        scene.set_points(5, np.zeros((1, 3)))
    with pytest.raises(ValueError, match="points"):
        scene.set_points(1, [[np.inf, 0, 0]])
    with pytest.raises(ValueError, match="max_rows"):
        aloa.Controller(pa10, scene, max_rows=0)
    with pytest.raises(ValueError, match="pairs_per_cloud"):
        aloa.Controller(pa10, scene, pairs_per_cloud=0)
    with pytest.raises(ValueError, match="cluster_radius"):
        aloa.Controller(pa10, scene, cluster_radius=-0.1)
