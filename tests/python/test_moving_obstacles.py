"""Moving obstacles from Python: Scene.set_velocity / set_acceleration, ObstacleTrajectory in
simulate (poses against closed forms), and the cbf scheme keeping its distance from a sphere
that rushes at the arm, where the paper's scheme, which ignores the sphere's motion, does
not."""

from __future__ import annotations

import numpy as np
import pytest

import aloa

ROBOT = aloa.Robot.pa10()


def test_set_velocity_and_acceleration_are_read_back_and_checked() -> None:
    scene = aloa.Scene([aloa.Sphere([0.3, 0.0, 0.8], 0.05), aloa.Point([0.0, 0.4, 0.5])])
    scene.set_velocity(0, [0.1, -0.2, 0.0], [0.0, 0.0, 1.5])
    scene.set_acceleration(1, [0.0, 0.0, -0.3])
    v, w = scene.obstacles[0].velocity
    assert np.array_equal(v, [0.1, -0.2, 0.0]) and np.array_equal(w, [0.0, 0.0, 1.5])
    a, alpha = scene.obstacles[1].acceleration
    assert np.array_equal(a, [0.0, 0.0, -0.3]) and np.array_equal(alpha, [0.0, 0.0, 0.0])
    # Setting the motion never moves the obstacle.
    assert np.array_equal(scene.obstacles[0].pose[:3, 3], [0.3, 0.0, 0.8])
    with pytest.raises(IndexError):
        scene.set_velocity(5, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="linear"):
        scene.set_velocity(0, [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="angular"):
        scene.set_velocity(0, [0.0, 0.0, 0.0], [1.0, 2.0])


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula, independent of the core's quaternions."""
    k = axis / np.linalg.norm(axis)
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))


def test_simulate_moves_obstacles_as_their_trajectories_say() -> None:
    start_a, start_b = np.array([0.6, 0.5, 0.9]), np.array([-0.5, 0.4, 1.4])
    scene = aloa.Scene([aloa.Sphere(start_a, 0.03), aloa.Sphere(start_b, 0.03)])
    centre, axis, speed = np.array([-0.5, 0.0, 1.4]), np.array([0.0, 0.3, 1.0]), 0.8
    line = aloa.ObstacleTrajectory.line([0.0, -0.05, 0.0])
    circle = aloa.ObstacleTrajectory.circle(centre, axis, speed)
    traj = aloa.simulate(
        ROBOT,
        scene,
        scheme="cbf",
        dt=0.01,
        duration=2.0,
        obstacle_trajectories={0: line, 1: circle},
    )
    poses = traj.obstacle_poses
    assert poses.shape == (len(traj.t), 2, 4, 4)
    for k in (0, 77, len(traj.t) - 1):
        t = traj.t[k]
        moved = start_a + np.array([0.0, -0.05 * t, 0.0])
        np.testing.assert_allclose(poses[k, 0, :3, 3], moved, atol=1e-12)
        expect = centre + _rotate(start_b - centre, axis, speed * t)
        np.testing.assert_allclose(poses[k, 1, :3, 3], expect, atol=1e-12)
        np.testing.assert_allclose(poses[k, :, :3, :3], np.broadcast_to(np.eye(3), (2, 3, 3)))
    # Static scenes record none.
    assert aloa.simulate(ROBOT, aloa.Scene([]), dt=0.01, duration=0.1).obstacle_poses is None
    with pytest.raises(ValueError, match="obstacle_trajectories"):
        aloa.simulate(ROBOT, scene, dt=0.01, obstacle_trajectories={0: "line"})
    with pytest.raises(IndexError):
        aloa.simulate(ROBOT, scene, dt=0.01, obstacle_trajectories={7: line})
    with pytest.raises(ValueError, match="axis"):
        aloa.ObstacleTrajectory.circle(centre, [0.0, 0.0, 0.0], 1.0)


def test_cbf_anticipates_a_sphere_rushing_at_the_arm() -> None:
    # The tip holds still (a zero-length path) while a sphere comes at the tool at 0.15 m/s.
    tip = ROBOT.tip_position(ROBOT.q0)
    sphere = aloa.Scene([aloa.Sphere(tip + np.array([0.0, 0.39, 0.0]), 0.04)])
    rush = {0: aloa.ObstacleTrajectory.line([0.0, -0.15, 0.0])}
    hold = aloa.Path.waypoints([[0.0, 0.0, 1e-9]], duration=2.5)
    runs = {
        scheme: aloa.simulate(
            ROBOT, sphere, path=hold, scheme=scheme, dt=0.01, obstacle_trajectories=rush
        ).summary()["min_distance"]
        for scheme in ("cbf", "aloa")
    }
    assert runs["cbf"] >= 0.0505, runs
    assert runs["aloa"] < 0.05, runs
