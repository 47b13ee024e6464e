"""Kinematics against Pinocchio (an independent implementation) on the shipped URDFs.

At 200+ seeded random states: the tip position, the tip's position Jacobian and Jdot·dq
agree to 1e-9. Pinocchio's counterpart of Jdot·dq is the tip frame's *classical* linear
acceleration at ddq = 0 in LOCAL_WORLD_ALIGNED (not the linear part of the spatial
acceleration or of getFrameJacobianTimeVariation·dq).
"""

from __future__ import annotations

import numpy as np
import pytest

import aloa
from conftest import ASSETS

pin = pytest.importorskip("pinocchio")

N_STATES = 200
TOL = 1e-9


@pytest.mark.parametrize("name", ["pa10", "panda"])
def test_tip_kinematics_agree_with_pinocchio(name, rng):
    urdf = ASSETS / f"{name}.urdf"
    robot = aloa.Robot.from_urdf(urdf)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    frame = model.getFrameId(robot.tip_link)
    assert frame < model.nframes, f"Pinocchio has no frame {robot.tip_link}"
    # Our joint i is Pinocchio's joint of the same name (its q/v index may differ).
    idx_q = [model.joints[model.getJointId(n)].idx_q for n in robot.joint_names]
    idx_v = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
    assert all(model.joints[model.getJointId(n)].nq == 1 for n in robot.joint_names)
    frame_type = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    worst = {"tip": 0.0, "J": 0.0, "Jdot_dq": 0.0}
    for _ in range(N_STATES):
        q = rng.uniform(robot.q_min, robot.q_max)
        dq = rng.uniform(robot.dq_min, robot.dq_max)
        q_pin = pin.neutral(model)
        v_pin = np.zeros(model.nv)
        q_pin[idx_q] = q
        v_pin[idx_v] = dq

        pin.forwardKinematics(model, data, q_pin, v_pin, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        tip = data.oMf[frame].translation
        acc = pin.getFrameClassicalAcceleration(model, data, frame, frame_type).linear
        jac = pin.computeFrameJacobian(model, data, q_pin, frame, frame_type)[:3, idx_v]

        ours_jdot = robot.jacobian_dot(q, dq)
        worst["tip"] = max(worst["tip"], np.abs(robot.tip_position(q) - tip).max())
        worst["J"] = max(worst["J"], np.abs(robot.jacobian(q) - jac).max())
        worst["Jdot_dq"] = max(
            worst["Jdot_dq"],
            np.abs(robot.bias_acceleration(q, dq) - acc).max(),
            np.abs(ours_jdot @ dq - acc).max(),
        )
    assert all(v <= TOL for v in worst.values()), worst
