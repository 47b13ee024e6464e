"""aloa.Robot against SPEC §3's test vectors, finite differences, and the URDF loader."""

from __future__ import annotations

import numpy as np
import pytest

import aloa
from conftest import ASSETS, DQ_SPEC, Q_SPEC


def test_pa10_model_matches_spec_table(pa10):
    assert pa10.dof == 8
    assert pa10.joint_names == [f"joint{i}" for i in range(1, 9)]
    q_max = [3.3777, 1.7639, 3.3777, 2.6834, 5.0666, 3.3777, 6.7555, 6.7555]
    np.testing.assert_allclose(pa10.q_max, q_max)
    np.testing.assert_allclose(pa10.q_min, -np.array(q_max))
    np.testing.assert_allclose(
        pa10.dq_max, [1, 1, 2, 2, 2 * np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi]
    )
    np.testing.assert_allclose(pa10.dq_min, -pa10.dq_max)
    np.testing.assert_allclose(pa10.ddq_max, 0.3)
    np.testing.assert_allclose(pa10.ddq_min, -0.3)
    pi = np.pi
    np.testing.assert_allclose(pa10.q0, [0, -pi / 4, 0, pi / 2, 0, -pi / 4, 0, -pi / 4])
    for name in ("q0", "q_min", "q_max", "dq_min", "dq_max", "ddq_min", "ddq_max"):
        value = getattr(pa10, name)
        assert value.dtype == np.float64 and value.shape == (8,)


def test_forward_kinematics_reproduces_spec_chain_points_at_q0(pa10):
    pts = pa10.forward_kinematics(pa10.q0)
    expected = [
        (0, 0, 0),
        (-0.318198, 0, 0.318198),
        (0.035355, 0, 0.671751),
        (0.035355, 0, 0.951751),
        (0.176777, 0, 1.093173),
    ]
    assert pts.shape == (5, 3) and pts.dtype == np.float64
    np.testing.assert_allclose(pts, expected, atol=1e-6)
    np.testing.assert_allclose(pa10.tip_position(pa10.q0), expected[-1], atol=1e-6)


def test_forward_kinematics_reproduces_spec_chain_points_at_second_vector(pa10):
    pts = pa10.forward_kinematics(Q_SPEC)
    expected = [
        (-0.206106, -0.063756, 0.394912),
        (-0.078981, 0.289822, 0.724794),
        (0.149950, 0.451013, 0.727610),
        (0.220416, 0.637860, 0.716525),
    ]
    np.testing.assert_allclose(pts[1:], expected, atol=1e-6)


def test_jacobian_and_bias_acceleration_match_spec_vectors(pa10):
    j = pa10.jacobian(pa10.q0)
    assert j.shape == (3, 8)
    np.testing.assert_allclose(
        j[0], [0, 1.093173, 0, 0.774975, 0, 0.421421, 0, -0.141421], atol=1e-6
    )
    expected = {
        "q0": (pa10.q0, (-0.160503, 0.022975, -0.122739)),
        "q": (Q_SPEC, (0.022844, -0.108027, -0.061120)),
    }
    for q, jdot_dq in expected.values():
        np.testing.assert_allclose(pa10.bias_acceleration(q, DQ_SPEC), jdot_dq, atol=1e-6)
        np.testing.assert_allclose(pa10.jacobian_dot(q, DQ_SPEC) @ DQ_SPEC, jdot_dq, atol=1e-6)


def test_jacobian_matches_central_differences_of_tip_position(pa10, rng):
    h = 1e-6
    for _ in range(5):
        q = rng.uniform(pa10.q_min, pa10.q_max)
        fd = np.column_stack(
            [
                (pa10.tip_position(q + h * e) - pa10.tip_position(q - h * e)) / (2 * h)
                for e in np.eye(8)
            ]
        )
        np.testing.assert_allclose(pa10.jacobian(q), fd, atol=1e-8)


def test_jacobian_dot_matches_finite_difference_along_dq(pa10, rng):
    h = 1e-6
    q, dq = rng.uniform(-1, 1, 8), rng.uniform(-1, 1, 8)
    fd = (pa10.jacobian(q + h * dq) - pa10.jacobian(q - h * dq)) / (2 * h)
    np.testing.assert_allclose(pa10.jacobian_dot(q, dq), fd, atol=1e-8)


def test_link_segments_join_consecutive_chain_points(pa10):
    seg = pa10.link_segments(Q_SPEC)
    pts = pa10.forward_kinematics(Q_SPEC)
    assert seg.shape == (pa10.n_links, 2, 3) == (4, 2, 3)
    np.testing.assert_allclose(seg[:, 0], pts[:-1], atol=1e-12)
    np.testing.assert_allclose(seg[:, 1], pts[1:], atol=1e-12)


def test_urdf_file_loads_the_same_pa10_as_the_embedded_model(pa10):
    loaded = aloa.Robot.from_urdf(ASSETS / "pa10.urdf")
    assert loaded.dof == 8 and loaded.joint_names == pa10.joint_names
    np.testing.assert_allclose(loaded.tip_position(Q_SPEC), pa10.tip_position(Q_SPEC))
    also = aloa.Robot.from_urdf(str(ASSETS / "pa10.urdf"), base_link="base_link", tip_link="link8")
    assert also.dof == 8 and also.tip_link == "link8"
    text = (ASSETS / "pa10.urdf").read_text()
    np.testing.assert_allclose(aloa.Robot.from_urdf_string(text).q0, pa10.q0)


def test_sub_chain_between_named_links_has_fewer_joints():
    sub = aloa.Robot.from_urdf(ASSETS / "pa10.urdf", base_link="link2", tip_link="link6")
    assert sub.dof == 4 and sub.joint_names == ["joint3", "joint4", "joint5", "joint6"]


def test_panda_has_seven_joints(panda):
    assert panda.dof == 7
    assert panda.jacobian(panda.q0).shape == (3, 7)
    assert "Robot(" in repr(panda)


def test_inputs_may_be_lists_ints_and_strided_views(pa10):
    base = np.zeros(16)
    base[::2] = Q_SPEC
    strided = base[::2]
    assert not strided.flags.c_contiguous
    expected = pa10.tip_position(Q_SPEC)
    np.testing.assert_allclose(pa10.tip_position(strided), expected)
    np.testing.assert_allclose(pa10.tip_position(list(Q_SPEC)), expected)
    np.testing.assert_allclose(pa10.tip_position(Q_SPEC[::-1][::-1]), expected)
    assert pa10.tip_position(np.zeros(8, dtype=np.int32)).dtype == np.float64
    np.testing.assert_allclose(pa10.tip_position(Q_SPEC.astype(np.float32)), expected, atol=1e-6)


@pytest.mark.parametrize("method", ["tip_position", "jacobian", "forward_kinematics"])
def test_outputs_are_fresh_float64_arrays(pa10, method):
    a = getattr(pa10, method)(pa10.q0)
    b = getattr(pa10, method)(pa10.q0)
    assert a.dtype == np.float64
    a[...] = 7.0
    assert not np.shares_memory(a, b) and (b != 7.0).any()


def test_a_number_sets_a_limit_of_every_joint():
    panda = aloa.Robot.panda()
    one = panda.with_limits(ddq_max=3.0, dq_max=2)
    full = panda.with_limits(ddq_max=np.full(panda.dof, 3.0), dq_max=np.full(panda.dof, 2.0))
    for name in ("ddq_min", "ddq_max", "dq_min", "dq_max"):
        np.testing.assert_array_equal(getattr(one, name), getattr(full, name))
    np.testing.assert_array_equal(one.ddq_min, np.full(panda.dof, -3.0))
    with pytest.raises(ValueError, match="ddq_max"):
        panda.with_limits(ddq_max=float("nan"))
    with pytest.raises(ValueError, match="ddq_max"):
        panda.with_limits(ddq_max=True)
