"""A Franka Panda on MuJoCo's physics avoiding a sphere that moves into its way.

    pip install ".[mujoco]"
    python examples/mujoco_panda.py              # headless: prints what happened
    python examples/mujoco_panda.py --view       # replays the cbf run in MuJoCo's viewer

The tip draws a 10 cm circle while a 5 cm ball slides across it at 10 cm/s. aloa's
controller runs at 1 kHz on the measured state; its accelerations become torques by
computed torque (MuJoCo integrates at 1 ms); the controller is told the ball's pose and
velocity every tick. The same run under the paper's scheme (``aloa``) and without obstacle
rows (the MAN baseline) shows what the sphere does. Measured once: ``cbf`` (the default)
keeps every mesh clear and aloa's distance at 51 mm (d_inner = 50 mm), giving up the
circle while the ball passes (212 mm tip error); ``aloa`` also keeps the meshes clear but,
ignoring the ball's speed, comes to 30 mm on its centre-line model (176 mm tip error);
MAN drives the meshes 4.5 mm into the ball (MuJoCo's contacts, and then more torque than
the drives have).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import aloa
import aloa.mujoco


def sphere_motion(start: np.ndarray, velocity: np.ndarray):
    """The ball's pose at time t: a straight line at constant speed."""

    def motion(t: float) -> dict[int, np.ndarray]:
        pose = np.eye(4)
        pose[:3, 3] = start + velocity * t
        return {0: pose}

    return motion


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--view", action="store_true", help="replay in MuJoCo's viewer")
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument(
        "--schemes", default="cbf,aloa,man", help="comma-separated; the first is replayed"
    )
    args = parser.parse_args()

    arm = aloa.mujoco.load("panda")
    robot = arm.robot()
    tip = robot.tip_position(robot.q0)
    # The ball crosses the tip's circle from the side at 10 cm/s.
    start = tip + np.array([-0.05, 0.4, -0.05])
    motion = sphere_motion(start, np.array([0.0, -0.1, 0.0]))
    path = aloa.Path.circle(radius=0.1, duration=args.duration)

    runs = {}
    schemes = args.schemes.split(",")
    for scheme in schemes:
        scene = aloa.Scene([aloa.Sphere(start, 0.05)])
        ctrl = aloa.Controller(robot, scene, scheme=scheme)
        t0 = time.perf_counter()
        res = aloa.mujoco.run(arm, ctrl, path, control_dt=1e-3, timestep=1e-3,
                              obstacle_motion=motion)
        s = res.summary()
        runs[scheme] = res
        print(
            f"{scheme:>5}: {res.status}; tip error max {s['max_error'] * 1e3:.2f} mm; "
            f"aloa's min distance {s['min_distance'] * 1e3:.1f} mm; MuJoCo mesh contacts in "
            f"{s['contact_ticks']} ticks (deepest {s['max_penetration'] * 1e3:.1f} mm"
            f"{', ' + ', '.join(s['contact_links']) if s['contact_links'] else ''}); "
            f"peak torque {s['max_torque_ratio']:.0%} of the limit; "
            f"{time.perf_counter() - t0:.1f} s wall ({arm.source})"
        )
    if args.view:
        replay(arm, runs[schemes[0]], motion)


def replay(arm: aloa.mujoco.Arm, res: aloa.mujoco.PhysicsRun, motion) -> None:
    """Plays the recorded run back in MuJoCo's passive viewer (needs a display)."""
    import mujoco
    import mujoco.viewer

    scene = res.trajectory.scene
    pm = aloa.mujoco.build_model(arm, scene, res.timestep, moving=frozenset({0}))
    d = mujoco.MjData(pm.model)
    with mujoco.viewer.launch_passive(pm.model, d) as viewer:
        for k, t in enumerate(res.trajectory.t):
            d.qpos[pm.tree.qpos_adr] = res.trajectory.q[k]
            W = pm.world_pose(motion(t)[0])
            d.mocap_pos[pm.obstacle_mocap[0]] = W[:3, 3]
            mujoco.mj_forward(pm.model, d)
            viewer.sync()
            time.sleep(res.control_dt)
            if not viewer.is_running():
                break


if __name__ == "__main__":
    main()
