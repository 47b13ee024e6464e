"""Every documented error: the right class, and a message naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

import aloa

NAN8 = [0.0, 0.0, float("nan"), 0.0, 0.0, 0.0, 0.0, 0.0]
REF = (np.zeros(3), np.zeros(3), np.zeros(3))


def test_exception_hierarchy():
    assert issubclass(aloa.UrdfError, aloa.AloaError)
    assert issubclass(aloa.AloaError, Exception)
    assert not issubclass(aloa.AloaError, ValueError)


@pytest.mark.parametrize(
    ("q", "match"),
    [
        (np.zeros(3), r"q: expected shape \(8,\), got \(3,\)"),
        (np.zeros((2, 8)), r"q: expected shape \(8,\), got \(2, 8\)"),
        (1.0, r"q: expected shape \(8,\), got \(\)"),
        (["a"] * 8, r"q: expected an array of float64"),
        ("abcdefgh", r"q: expected an array of float64"),
        ([[1, 2], [3]], r"q: expected an array of float64"),
        (NAN8, r"q: values must be finite"),
        (np.full(8, np.inf), r"q: values must be finite"),
        (None, r"q: expected shape"),
    ],
)
def test_bad_joint_vectors_raise_value_error_naming_q(pa10, q, match):
    with pytest.raises(ValueError, match=match):
        pa10.tip_position(q)


def test_every_robot_query_checks_its_arguments(pa10):
    with pytest.raises(ValueError, match="q:"):
        pa10.jacobian(np.zeros(7))
    with pytest.raises(ValueError, match="dq:"):
        pa10.jacobian_dot(np.zeros(8), np.zeros(9))
    with pytest.raises(ValueError, match="dq:"):
        pa10.bias_acceleration(np.zeros(8), NAN8)
    with pytest.raises(ValueError, match="q:"):
        pa10.forward_kinematics([1, 2])


def test_missing_urdf_file_raises_urdf_error(tmp_path):
    with pytest.raises(aloa.UrdfError, match="cannot read URDF file"):
        aloa.Robot.from_urdf(tmp_path / "nope.urdf")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("<robot name='x'><link name='a'>", "malformed"),
        ("not xml at all", "malformed"),
        ("<robot name='x'><link name='a'/></robot>", None),
        (
            "<robot name='x'><link name='a'/><link name='b'/>"
            "<joint name='j' type='revolute'><parent link='a'/><child link='c'/>"
            "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/>"
            "</joint></robot>",
            None,
        ),
    ],
)
def test_malformed_urdf_raises_urdf_error(tmp_path, text, match):
    f = tmp_path / "bad.urdf"
    f.write_text(text)
    with pytest.raises(aloa.UrdfError, match=match):
        aloa.Robot.from_urdf(f)
    with pytest.raises(aloa.AloaError):
        aloa.Robot.from_urdf_string(text)


def test_unknown_base_or_tip_link_raises_urdf_error():
    from conftest import ASSETS

    with pytest.raises(aloa.UrdfError, match="no_such_link"):
        aloa.Robot.from_urdf(ASSETS / "pa10.urdf", tip_link="no_such_link")


@pytest.mark.parametrize(
    ("settings", "name"),
    [
        ({"kp": -1.0}, "kp"),
        ({"kv": 0.0}, "kv"),
        ({"alpha": -0.5}, "alpha"),
        ({"beta": float("nan")}, "beta"),
        ({"margin": float("inf")}, "margin"),
        ({"d_inner": 0.2}, "d_outer"),  # d_inner > d_outer (0.12)
        ({"d_inner": 0.1, "d_outer": 0.05}, "d_outer"),
        ({"d_inner": -0.01}, "d_inner"),
        ({"tol": 0.0}, "tol"),
        ({"tol": -1e-9}, "tol"),
        ({"max_iter": 0}, "max_iter"),
        ({"max_iter": -5}, "max_iter"),
        ({"max_iter": 2.5}, "max_iter"),
        ({"alpha": "fast"}, "alpha"),
        ({"on_failure": "explode"}, "on_failure"),
        ({"relax_weight": -1.0}, "relax_weight"),
    ],
)
def test_bad_settings_raise_value_error_naming_the_setting(pa10, window, settings, name):
    with pytest.raises(ValueError, match=name):
        aloa.Controller(pa10, window, **settings)
    with pytest.raises(ValueError, match=name):
        aloa.simulate(pa10, window, duration=0.1, dt=0.01, **settings)
    with pytest.raises(ValueError, match=name):
        aloa.scenario("fig3").simulate(duration=0.1, dt=0.01, **settings)


def test_unknown_setting_is_a_type_error(pa10, window):
    with pytest.raises(TypeError, match="gamma"):
        aloa.Controller(pa10, window, gamma=1.0)
    with pytest.raises(TypeError, match="gamma"):
        aloa.simulate(pa10, window, gamma=1.0)


def test_unknown_names_raise_value_error(pa10, window):
    with pytest.raises(ValueError, match="scheme"):
        aloa.Controller(pa10, window, scheme="fast")
    with pytest.raises(ValueError, match="solver"):
        aloa.Controller(pa10, window, solver="gurobi")
    with pytest.raises(ValueError, match="scheme"):
        aloa.Controller(pa10, window, scheme=3)
    with pytest.raises(ValueError, match="path"):
        aloa.simulate(pa10, window, path="square")
    with pytest.raises(ValueError, match="path"):
        aloa.simulate(pa10, window, path=42)
    with pytest.raises(ValueError, match="path"):
        aloa.paths.named("spiral")
    with pytest.raises(ValueError, match="name"):
        aloa.Scene.paper("door")
    with pytest.raises(ValueError, match="scenario"):
        aloa.scenario("fig10")
    with pytest.raises(ValueError, match="solver"):
        aloa.solve_qp(np.eye(2), np.zeros(2), solver="osqp")


def test_step_checks_every_argument(pa10, window):
    ctrl = aloa.Controller(pa10, window)
    q, dq = pa10.q0, np.zeros(8)
    for args, name in [
        ((np.zeros(7), dq, *REF), "q"),
        ((q, NAN8, *REF), "dq"),
        ((q, dq, [0, 0], REF[1], REF[2]), "r"),
        ((q, dq, REF[0], [np.nan, 0, 0], REF[2]), "dr"),
        ((q, dq, REF[0], REF[1], "xyz"), "ddr"),
    ]:
        with pytest.raises(ValueError, match=f"^{name}:"):
            ctrl.step(*args)


def test_simulation_options_are_checked(pa10, window):
    for kwargs, name in [
        ({"dt": -0.01}, "dt"),
        ({"dt": 0.0}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"dt": "small"}, "dt"),
        ({"duration": -1.0}, "duration"),
        ({"q0": np.zeros(3)}, "q0"),
        ({"q0": NAN8}, "q0"),
        ({"dq0": np.zeros(9)}, "dq0"),
    ]:
        with pytest.raises(ValueError, match=name):
            aloa.simulate(pa10, window, **kwargs)


def test_bad_obstacles_raise_value_error():
    with pytest.raises(ValueError, match="p:"):
        aloa.Point([0, 0])
    with pytest.raises(ValueError, match="radius"):
        aloa.Sphere([0, 0, 0], -0.1)
    with pytest.raises(ValueError, match="radius"):
        aloa.Sphere([0, 0, 0], "big")
    with pytest.raises(ValueError, match="center"):
        aloa.Sphere([0, np.nan, 0], 0.1)
    with pytest.raises(ValueError, match="half"):
        aloa.Box([0, 0, 0], [0.1, -0.1, 0.1])
    with pytest.raises(ValueError, match="rotation"):
        aloa.Box([0, 0, 0], [0.1, 0.1, 0.1], rotation=2 * np.eye(3))
    with pytest.raises(ValueError, match="rotation"):
        aloa.Box([0, 0, 0], [0.1, 0.1, 0.1], rotation=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="vertices"):
        aloa.Window([[0, 0, 0]])
    with pytest.raises(ValueError, match="vertices"):
        aloa.Window(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="hull"):
        aloa.ConvexHull(np.zeros((0, 3)))
    with pytest.raises(TypeError):
        aloa.Scene([aloa.Point([0, 0, 0]), "not an obstacle"])


def test_bad_poses_and_indices(pa10):
    scene = aloa.Scene([aloa.Point([0, 0, 1])])
    with pytest.raises(IndexError):
        scene.set_pose(3, np.eye(4))
    with pytest.raises(ValueError, match="pose"):
        scene.set_pose(0, np.eye(3))
    bad = np.eye(4)
    bad[3, 0] = 1.0
    with pytest.raises(ValueError, match="pose"):
        scene.set_pose(0, bad)
    with pytest.raises(ValueError, match="cutoff"):
        scene.distances(pa10, pa10.q0, cutoff=float("nan"))


def test_bad_paths():
    with pytest.raises(ValueError, match="size"):
        aloa.paths.circle(radius=-0.2)
    with pytest.raises(ValueError, match="duration"):
        aloa.paths.circle(duration=0.0)
    with pytest.raises(ValueError, match="tilt"):
        aloa.paths.circle(tilt=float("nan"))
    with pytest.raises(ValueError, match="radius"):
        aloa.paths.circle(radius="wide")
    with pytest.raises(ValueError, match="waypoints"):
        aloa.paths.waypoints([[0.1, 0, 0], [0.1, 0, 0]], duration=1.0)
    with pytest.raises(ValueError, match="points"):
        aloa.paths.waypoints([[0.1, 0]], duration=1.0)
    with pytest.raises(ValueError, match="t:"):
        aloa.paths.circle().evaluate(float("nan"), [0, 0, 0])
    with pytest.raises(ValueError, match="start"):
        aloa.paths.circle().evaluate(1.0, [0, 0])


def test_bad_qps_raise_value_error():
    eye = np.eye(3)
    with pytest.raises(ValueError, match="Q"):
        aloa.solve_qp(np.ones((3, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="p"):
        aloa.solve_qp(eye, np.zeros(2))
    with pytest.raises(ValueError, match="J"):
        aloa.solve_qp(eye, np.zeros(3), J=np.ones((1, 4)), d=[0.0])
    with pytest.raises(ValueError, match="d"):
        aloa.solve_qp(eye, np.zeros(3), J=np.ones((1, 3)), d=[0.0, 1.0])
    with pytest.raises(ValueError, match="b"):
        aloa.solve_qp(eye, np.zeros(3), A=np.ones((2, 3)))
    with pytest.raises(ValueError, match="lower"):
        aloa.solve_qp(eye, np.zeros(3), lower=[0, np.nan, 0])
    with pytest.raises(ValueError, match="Q"):
        aloa.solve_qp(np.array([[1.0, 2.0], [0.0, 1.0]]), np.zeros(2))  # not symmetric
    with pytest.raises(ValueError, match="Q"):
        aloa.solve_qp([[1.0, np.inf], [np.inf, 1.0]], np.zeros(2))
    with pytest.raises(ValueError, match="tol"):
        aloa.solve_qp(eye, np.zeros(3), tol=-1.0)
    with pytest.raises(ValueError, match="max_iter"):
        aloa.solve_qp(eye, np.zeros(3), max_iter=0)
    # Infinite bounds are "no bound", not an error.
    res = aloa.solve_qp(eye, np.ones(3), lower=[-np.inf] * 3, upper=[np.inf, 0.0, np.inf])
    np.testing.assert_allclose(res.x, -np.ones(3), atol=1e-9)
