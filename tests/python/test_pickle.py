"""Robots and paths pickle (for a campaign's workers in other processes): the copy is the same
model to the last bit — its kinematics, limits (infinite ones included) and a whole run."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import aloa
from conftest import ASSETS


def robots():
    pa10 = aloa.Robot.pa10()
    yield pa10
    yield aloa.Robot.panda()
    # Loaded from a file, with infinite velocity limits, a new home and a base pose.
    with pytest.warns(aloa.UrdfWarning, match="acceleration limit"):
        mixed = aloa.Robot.from_urdf(str(ASSETS / "mixed.urdf"))
    pose = np.eye(4)
    pose[:3, 3] = [0.1, -0.2, 0.3]
    yield mixed.with_limits(dq_max=np.full(mixed.dof, np.inf)).with_base_pose(pose)
    yield pa10.with_home(pa10.q0 + 0.1).with_tip_offset(np.array([0.0, 0.0, 0.05]))


@pytest.mark.parametrize("robot", list(robots()), ids=lambda r: r.name)
def test_a_pickled_robot_is_the_same_robot(robot):
    copy = pickle.loads(pickle.dumps(robot))
    assert (copy.name, copy.dof, copy.joint_names) == (robot.name, robot.dof, robot.joint_names)
    for limit in ("q_min", "q_max", "dq_min", "dq_max", "ddq_min", "ddq_max", "q0"):
        np.testing.assert_array_equal(getattr(copy, limit), getattr(robot, limit))
    np.testing.assert_array_equal(copy.base_pose, robot.base_pose)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, dq = rng.uniform(-1, 1, robot.dof), rng.uniform(-1, 1, robot.dof)
        np.testing.assert_array_equal(copy.tip_pose(q), robot.tip_pose(q))
        np.testing.assert_array_equal(copy.jacobian_dot(q, dq), robot.jacobian_dot(q, dq))
        np.testing.assert_array_equal(copy.link_segments(q), robot.link_segments(q))


def test_a_pickled_path_gives_the_same_run():
    pa10 = aloa.Robot.pa10()
    waypoints = aloa.Path.waypoints(np.array([[0, 0, 0], [0.05, 0.02, 0.0], [0.1, 0.0, 0.03]]), 2.0)
    turned = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    paths = (
        aloa.Path.rhodonea(),
        aloa.Path.circle(radius=0.1, duration=3.0),
        waypoints,
        aloa.Path.circle(center=[0.0, 0.08, 0.0], normal=[0.3, 0.0, 1.0], duration=3.0),
        aloa.Path.moves([[0.05, 0.0, 0.0], [0.05, 0.05, 0.02]], [1.0, 1.5]),
        aloa.Path.line([0.0, 0.06, 0.0], 2.0).with_orientations([1.0], [turned]),
    )
    start = pa10.tip_position(pa10.q0)
    for path in paths:
        copy = pickle.loads(pickle.dumps(path))
        assert repr(copy) == repr(path)
        for t in (0.0, 0.7, 1.9):
            for a, b in zip(copy.evaluate(t, start), path.evaluate(t, start)):
                np.testing.assert_array_equal(a, b)
            for a, b in zip(copy.orientation(t), path.orientation(t)):
                np.testing.assert_array_equal(a, b)
        scene = aloa.Scene.paper("point")
        a = aloa.simulate(pa10, scene, path=path, dt=0.01, duration=2.0)
        b = aloa.simulate(pickle.loads(pickle.dumps(pa10)), scene, path=copy, dt=0.01, duration=2.0)
        np.testing.assert_array_equal(a.q, b.q)


def test_a_damaged_pickle_is_refused_by_name():
    with pytest.raises(ValueError, match="not a pickled aloa robot"):
        aloa._aloa._robot_from_state(b"\x00garbage")
    with pytest.raises(ValueError, match="kind"):
        aloa._aloa._path_from_state("spiral", b"")
