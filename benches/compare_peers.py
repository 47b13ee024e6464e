"""aloa against its peers, side by side in one process, on the same inputs.

Run by hand (not in CI), from the repository root, after ``pip install ".[bench]"``::

    python benches/compare_peers.py            # writes benches/RESULTS.md
    python benches/compare_peers.py --quick    # fewer repetitions, a smoke run

What it measures (see RESULTS.md for the numbers and the method):

- QP: the QPs the controller builds along the paper's fig3 and fig7 runs at dt = 1 ms
  (``Controller.last_qp()``, 10 001 each), solved by ``aloa.QpSolver`` (the eq.-19 solver
  warm-started as the controller does), ``aloa.solve_qp`` (cold) and, through their Python
  bindings, quadprog, daqp, ProxQP (proxsuite, dense), OSQP and Clarabel. Every answer is
  checked against aloa's (|dx|_inf <= 1e-6) before the timings count.
- Kinematics: tip position, position Jacobian and its time derivative for
  ``assets/pa10.urdf``, aloa against Pinocchio, at the states of the fig3 run.
- Control step: ``aloa.Controller.step`` along fig3 against NEO (roboticstoolbox-python's
  velocity-level QP controller with collision dampers) on its own Panda example scene.
- In Rust (``cargo bench``, optional): the warm-started eq.-19 solve and Clarabel on the
  same QP sequences, the whole step, and the kinematics, without the Python call.

Every Python-level timing uses one loop for everyone: ``time.perf_counter_ns`` around a
single call, inputs converted to each library's own format beforehand, a warm-up pass,
the garbage collector off while timing, and several passes over the whole input sequence;
median and p99 are over all timed calls.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import importlib.metadata
import os
import pathlib
import platform
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import aloa

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benches" / "RESULTS.md"
NOTES_BEGIN = "<!-- notes:begin (kept when the script rewrites this file) -->"
NOTES_END = "<!-- notes:end -->"
AGREE_TOL = 1e-6
CLARABEL_TOL = 1e-10
OSQP_SETTINGS = dict(
    verbose=False,
    eps_abs=1e-9,
    eps_rel=1e-9,
    polishing=True,
    warm_starting=False,
    max_iter=100_000,
)
QP_KEYS = ("Q", "p", "J", "d", "A", "b", "lower", "upper")


# ---------------------------------------------------------------------------- timing


def timed(
    fn: Callable[[Any], Any],
    inputs: Sequence[Any],
    reps: int,
    warmup: int = 200,
    before: Callable[[Any], Any] | None = None,
):
    """Times ``fn(a)`` for each input, ``reps`` passes in order after a warm-up;
    ``before(a)``, if given, runs first, outside the timed region.

    Returns the per-call times (ns) and the outputs of the first timed pass.
    """
    for a in inputs[:warmup]:
        if before is not None:
            before(a)
        fn(a)
    ns = np.empty(reps * len(inputs), dtype=np.int64)
    outs: list[Any] = [None] * len(inputs)
    clock = time.perf_counter_ns
    gc.collect()
    gc.disable()
    try:
        i = 0
        for r in range(reps):
            for j, a in enumerate(inputs):
                if before is not None:
                    before(a)
                t0 = clock()
                out = fn(a)
                t1 = clock()
                ns[i] = t1 - t0
                i += 1
                if r == 0:
                    outs[j] = out
    finally:
        gc.enable()
    return ns, outs


def stats(ns: np.ndarray) -> dict[str, float]:
    return {"median": float(np.median(ns)), "p99": float(np.percentile(ns, 99)), "n": len(ns)}


def fmt_us(ns: float) -> str:
    us = ns / 1e3
    return f"{us:.2f}" if us < 10 else f"{us:.1f}" if us < 1000 else f"{us:.0f}"


# ------------------------------------------------------------------ recorded inputs


def replay(name: str):
    """The fig run at dt = 1 ms (``aloa.simulate``), replayed step by step through a fresh
    controller: its states, references and QPs, in order."""
    traj = aloa.scenario(name).simulate(dt=1e-3)
    robot, scene, settings = traj.robot, traj.scene, traj.settings
    start = robot.tip_position(robot.q0)
    r, dr, ddr = traj.path.sample(traj.t, start)
    states = [
        (
            np.ascontiguousarray(traj.q[k]),
            np.ascontiguousarray(traj.dq[k]),
            np.ascontiguousarray(r[k]),
            np.ascontiguousarray(dr[k]),
            np.ascontiguousarray(ddr[k]),
        )
        for k in range(len(traj))
    ]
    ctrl = aloa.Controller(robot, scene, **settings)
    qps = []
    worst = 0.0
    for k, s in enumerate(states):
        out = ctrl.step(*s)
        worst = max(worst, float(np.abs(out.ddq - traj.ddq[k]).max()))
        qps.append(ctrl.last_qp())
    # The replay is the run: the same states give the same QPs and commands.
    assert worst <= 1e-9, f"{name}: replay differs from the run by {worst:.1e}"
    return {
        "robot": robot,
        "scene": scene,
        "settings": settings,
        "states": states,
        "qps": qps,
        "summary": traj.summary(),
    }


# ---------------------------------------------------------------------- QP solvers
# Each entry: (label, how it is called, prepare(qp) -> native input, solve(native) -> x).
# prepare runs outside the timed loop; solve is what is timed.


def qp_solvers(max_ineq: int) -> list[tuple[str, str, Callable, Callable]]:
    out: list[tuple[str, str, Callable, Callable]] = []
    n_eq = 3

    def aloa_args(qp):
        return tuple(qp[k] for k in QP_KEYS), list(qp["row_keys"])

    warm = aloa.QpSolver(8, n_eq, max_ineq)

    def aloa_warm(a):
        return warm.solve(*a[0], row_keys=a[1]).x

    out.append(
        (
            "aloa.QpSolver (PC, warm)",
            "eq.-19 solver kept between solves, rows keyed by pair as in the controller; tol 1e-9",
            aloa_args,
            aloa_warm,
        )
    )
    out.append(
        (
            "aloa.solve_qp (PC, cold)",
            "stateless: a fresh solver per call, cold start; tol 1e-9",
            lambda qp: tuple(qp[k] for k in QP_KEYS),
            lambda a: aloa.solve_qp(*a).x,
        )
    )

    try:
        import quadprog

        def qp_prep(qp):
            n = len(qp["p"])
            eye = np.eye(n)
            # min 1/2 x'Gx - a'x  s.t.  C'x >= b, the first meq columns equalities.
            C = np.hstack([qp["J"].T, -qp["A"].T, eye, -eye])
            b = np.concatenate([qp["d"], -qp["b"], qp["lower"], -qp["upper"]])
            return (np.array(qp["Q"]), -qp["p"], np.ascontiguousarray(C), b, len(qp["d"]))

        out.append(
            (
                "quadprog",
                "solve_qp(G, a, C, b, meq): Goldfarb-Idnani dual active set, cold; bounds as rows",
                qp_prep,
                lambda a: quadprog.solve_qp(*a)[0],
            )
        )
    except ImportError:
        pass

    try:
        import daqp

        def daqp_prep(qp):
            n, m, k = len(qp["p"]), len(qp["d"]), len(qp["b"])
            A = np.ascontiguousarray(np.vstack([qp["J"], qp["A"]]))
            bu = np.concatenate([qp["upper"], qp["d"], qp["b"]])
            bl = np.concatenate([qp["lower"], qp["d"], np.full(k, -1e30)])
            sense = np.array([0] * n + [5] * m + [0] * k, dtype=np.intc)
            return (np.array(qp["Q"]), np.array(qp["p"]), A, bu, bl, sense)

        out.append(
            (
                "daqp",
                "daqp.solve(H, f, A, bu, bl, sense): dual active set, cold; simple bounds native",
                daqp_prep,
                lambda a: daqp.solve(*a)[0],
            )
        )
    except ImportError:
        pass

    try:
        from proxsuite import proxqp

        def prox_prep(qp):
            k = len(qp["b"])
            return dict(
                H=np.array(qp["Q"]),
                g=np.array(qp["p"]),
                A=np.array(qp["J"]),
                b=np.array(qp["d"]),
                C=np.array(qp["A"]).reshape(k, len(qp["p"])),
                l=np.full(k, -1e20),
                u=np.array(qp["b"]),
                l_box=np.array(qp["lower"]),
                u_box=np.array(qp["upper"]),
                eps_abs=1e-9,
                eps_rel=0.0,
            )

        out.append(
            (
                "ProxQP (proxsuite dense)",
                "proxqp.dense.solve(H, g, A, b, C, l, u, l_box, u_box), eps_abs 1e-9, cold",
                prox_prep,
                lambda a: proxqp.dense.solve(**a).x,
            )
        )
    except ImportError:
        pass

    try:
        import osqp
        from scipy import sparse

        def full_pattern_csc(dense_rows: np.ndarray, n: int) -> sparse.csc_matrix:
            # [dense rows; I] with every entry of the dense rows stored (zeros too), so the
            # pattern depends only on the row count and one OSQP object per count can be
            # updated in place from tick to tick.
            r = dense_rows.shape[0]
            indices = np.concatenate([np.r_[np.arange(r), r + j] for j in range(n)])
            data = np.concatenate([np.r_[dense_rows[:, j], 1.0] for j in range(n)])
            indptr = np.arange(0, (r + 1) * n + 1, r + 1)
            return sparse.csc_matrix((data, indices, indptr), shape=(r + n, n))

        def osqp_prep(qp):
            n = len(qp["p"])
            A = full_pattern_csc(np.vstack([qp["J"], qp["A"].reshape(-1, n)]), n)
            lo = np.concatenate([qp["d"], np.full(len(qp["b"]), -np.inf), qp["lower"]])
            hi = np.concatenate([qp["d"], qp["b"], qp["upper"]])
            P = sparse.csc_matrix(np.triu(qp["Q"]))
            return (P, np.array(qp["p"]), A, lo, hi)

        osqp_by_rows: dict[int, Any] = {}

        def osqp_solve(a):
            P, q, A, lo, hi = a
            s = osqp_by_rows.get(A.shape[0])
            if s is None:
                # Made once per row count (~0.7 ms through the Python wrapper), as a control
                # loop would; every later tick updates the data and refactors.
                # Copies: the wrapper keeps the arrays given to setup as its storage, and
                # update() writes into them (seen as corrupted inputs on later passes).
                s = osqp.OSQP()
                s.setup(P.copy(), q.copy(), A.copy(), lo.copy(), hi.copy(), **OSQP_SETTINGS)
                osqp_by_rows[A.shape[0]] = s
            else:
                s.update(q=q, l=lo, u=hi, Px=P.data, Ax=A.data)
            return s.solve().x

        out.append(
            (
                "OSQP",
                "one OSQP object per row count, update(q, l, u, Px, Ax) + solve() per QP; "
                "eps_abs = eps_rel = 1e-9, polishing on, warm start off; bounds as rows",
                osqp_prep,
                osqp_solve,
            )
        )
    except ImportError:
        pass

    try:
        import clarabel
        from scipy import sparse

        settings = clarabel.DefaultSettings()
        settings.verbose = False
        # At the defaults (1e-8) x is off by up to ~5e-5 where a constraint is weakly
        # active; these meet the 1e-6 check.
        settings.tol_gap_abs = settings.tol_gap_rel = CLARABEL_TOL
        settings.tol_feas = CLARABEL_TOL

        def cl_prep(qp):
            n, m = len(qp["p"]), len(qp["d"])
            eye = np.eye(n)
            A = sparse.csc_matrix(np.vstack([qp["J"], qp["A"], eye, -eye]))
            b = np.concatenate([qp["d"], qp["b"], qp["upper"], -qp["lower"]])
            cones = [clarabel.ZeroConeT(m), clarabel.NonnegativeConeT(len(b) - m)]
            return (sparse.csc_matrix(np.triu(qp["Q"])), np.array(qp["p"]), A, b, cones)

        out.append(
            (
                "Clarabel (Python)",
                f"DefaultSolver(P, q, A, b, cones, settings).solve() per QP, tol_gap_abs = "
                f"tol_gap_rel = tol_feas = {CLARABEL_TOL:g} (defaults 1e-8 miss the 1e-6 check)",
                cl_prep,
                lambda a: np.asarray(clarabel.DefaultSolver(*a, settings).solve().x),
            )
        )
    except ImportError:
        pass
    return out


def bench_qps(runs: dict[str, dict], reps: int) -> dict[str, Any]:
    res: dict[str, Any] = {}
    for fig, run in runs.items():
        qps = run["qps"]
        ref = [aloa.solve_qp(*(qp[k] for k in QP_KEYS)) for qp in qps]
        assert all(r.status == "solved" for r in ref)
        ref_x = [r.x for r in ref]
        max_ineq = len(run["robot"].link_segments(run["robot"].q0)) * len(run["scene"])
        rows = np.array([qp["n_ineq"] for qp in qps])
        res[fig] = {"rows": rows, "solvers": {}}
        for label, how, prep, solve in qp_solvers(max_ineq):
            native = [prep(qp) for qp in qps]
            ns, xs = timed(solve, native, reps)
            gap = np.array([np.abs(np.asarray(x) - r).max() for x, r in zip(xs, ref_x)])
            res[fig]["solvers"][label] = {
                "how": how,
                **stats(ns),
                "max_dx": float(gap.max()),
                "mismatches": int((gap > AGREE_TOL).sum()),
            }
            print(
                f"  qp {fig} {label:28s} median {fmt_us(np.median(ns)):>7s} us "
                f"p99 {fmt_us(np.percentile(ns, 99)):>7s} us  max|dx| {gap.max():.1e}",
                flush=True,
            )
    return res


# ---------------------------------------------------------------------- kinematics


def bench_kinematics(states: list, reps: int) -> dict[str, Any]:
    urdf = ROOT / "assets" / "pa10.urdf"
    robot = aloa.Robot.from_urdf(urdf)
    inputs = [(s[0], s[1]) for s in states]

    def ours(a):
        q, dq = a
        return robot.tip_position(q), robot.jacobian(q), robot.jacobian_dot(q, dq)

    out: dict[str, Any] = {}
    ns, ref = timed(ours, inputs, reps)
    out["aloa"] = {
        "how": "robot.tip_position(q), robot.jacobian(q), robot.jacobian_dot(q, dq)",
        **stats(ns),
    }
    try:
        import pinocchio as pin
    except ImportError:
        return out
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    frame = model.getFrameId(robot.tip_link)
    idx = [model.joints[model.getJointId(n)].idx_q for n in robot.joint_names]
    assert idx == list(range(robot.dof)), "joint order differs from Pinocchio's"
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def theirs(a):
        q, dq = a
        # One pass for placements, joint Jacobians and their time variation.
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        pin.updateFramePlacement(model, data, frame)
        return (
            data.oMf[frame].translation.copy(),
            pin.getFrameJacobian(model, data, frame, lwa)[:3],
            pin.getFrameJacobianTimeVariation(model, data, frame, lwa)[:3],
        )

    ns, got = timed(theirs, inputs, reps)
    gap = max(max(np.abs(x - y).max() for x, y in zip(a, b)) for a, b in zip(got, ref))
    out["Pinocchio"] = {
        "how": "computeJointJacobiansTimeVariation, updateFramePlacement, getFrameJacobian "
        "and getFrameJacobianTimeVariation (LOCAL_WORLD_ALIGNED, rows 0-2)",
        **stats(ns),
        "max_dx": float(gap),
    }
    return out


# --------------------------------------------------------------------- control step


def bench_aloa_step(run: dict, reps: int) -> dict[str, Any]:
    ctrl = aloa.Controller(run["robot"], run["scene"], **run["settings"])
    ns, _ = timed(lambda s: ctrl.step(*s), run["states"], reps)
    return {
        "how": "Controller.step(q, dq, r, dr, ddr) along fig3 (PA10 + tool, window), "
        "states replayed in order",
        **stats(ns),
        "rows": np.array([qp["n_ineq"] for qp in run["qps"]]),
    }


def neo_controller():
    """NEO as in roboticstoolbox-python's example (Haviland & Corke 2021): Panda, two
    spheres moving at 0.2 m/s, a goal pose offset from the ready pose; quadprog through
    qpsolvers. Returns (step(q, t) -> (qd, qp), qp_solve(qp) -> x, state sequence)."""
    import qpsolvers
    import roboticstoolbox as rtb
    import spatialgeometry as sg
    import spatialmath as sm

    panda = rtb.models.Panda()
    n = 7
    start = [np.array([0.52, 0.4, 0.3]), np.array([0.1, 0.35, 0.65])]
    vel = np.array([0.0, -0.2, 0.0, 0.0, 0.0, 0.0])
    spheres = [sg.Sphere(radius=0.05, pose=sm.SE3(*p)) for p in start]
    for s in spheres:
        s.v = vel
    Tep = panda.fkine(panda.qr) * sm.SE3.Tx(0.2) * sm.SE3.Ty(0.2) * sm.SE3.Tz(0.35)
    first, last = panda.link_dict["panda_link1"], panda.link_dict["panda_hand"]
    lb = -np.r_[panda.qdlim[:n], 10 * np.ones(6)]
    ub = np.r_[panda.qdlim[:n], 10 * np.ones(6)]

    def place(t):
        # The simulator's part (the example's env.step): not timed.
        for s, p in zip(spheres, start):
            s.T = sm.SE3(*(p + vel[:3] * t)).A
            s.update()

    def step(q):
        # The collision shapes follow q: what Swift's env.step does in the example, and
        # what Robot.closest_point does itself before measuring.
        panda.q = q
        panda._update_link_tf(q)
        panda.update()
        Te = panda.fkine(q)
        eTep = Te.inv() * Tep
        e = np.sum(np.abs(np.r_[eTep.t, eTep.rpy() * np.pi / 180]))
        v, _ = rtb.p_servo(Te, Tep, 0.5, 0.01)
        Q = np.eye(n + 6)
        Q[:n, :n] *= 0.01
        Q[n:, n:] = (1 / e) * np.eye(6)
        Aeq = np.c_[panda.jacobe(q), np.eye(6)]
        beq = v.reshape((6,))
        Ain = np.zeros((n + 6, n + 6))
        bin_ = np.zeros(n + 6)
        Ain[:n, :n], bin_[:n] = panda.joint_velocity_damper(q, 0.05, 0.9, n)
        for s in spheres:
            c_Ain, c_bin = panda.link_collision_damper(
                s, q[:n], 0.3, 0.05, 1.0, start=first, end=last
            )
            if c_Ain is not None and c_bin is not None:
                c_Ain = np.c_[c_Ain, np.zeros((c_Ain.shape[0], 6))]
                Ain = np.r_[Ain, c_Ain]
                bin_ = np.r_[bin_, c_bin]
        c = np.r_[-panda.jacobm(q).reshape((n,)), np.zeros(6)]
        qp = (Q, c, Ain, bin_, Aeq, beq, lb, ub)
        return qp_solve(qp), qp

    def qp_solve(qp):
        Q, c, Ain, bin_, Aeq, beq, lo, hi = qp
        return qpsolvers.solve_qp(Q, c, Ain, bin_, Aeq, beq, lb=lo, ub=hi, solver="quadprog")

    return panda, place, step, qp_solve


def bench_neo(reps: int, steps: int) -> dict[str, Any]:
    try:
        panda, place, step, qp_solve = neo_controller()
    except ImportError as e:
        return {"error": f"not installed: {e}"}
    dt = 0.01
    q = panda.qr.copy()
    states, qps = [], []
    for k in range(steps):
        place(k * dt)
        qd, qp = step(q)
        if qd is None:
            break  # the QP turned infeasible (spheres swept into the arm): end of the run
        states.append((q.copy(), k * dt))
        qps.append(qp)
        q = q + qd[:7] * dt

    # The spheres' motion is the simulator's part: done before each step, not timed.
    ns, _ = timed(lambda s: step(s[0])[0], states, reps, warmup=10, before=lambda s: place(s[1]))
    qp_ns, _ = timed(qp_solve, qps, reps, warmup=10)
    rows = np.array([qp[2].shape[0] - 13 for qp in qps])
    return {
        "how": "the example's step: the collision shapes moved to q, fkine, p_servo, jacobe, "
        "joint and link collision dampers (coal distances from the Panda's collision "
        "primitives, link 1 to hand, to each sphere), jacobm, "
        "qpsolvers.solve_qp(solver='quadprog')",
        "step": stats(ns),
        "qp": stats(qp_ns),
        "rows": rows,
        "steps": len(states),
    }


# ---------------------------------------------------------------------- Rust side


def cargo_bench(args: list[str]) -> str:
    cmd = ["cargo", "bench", "--quiet", *args]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True)
    return out.stdout


def bench_rust() -> dict[str, Any]:
    if shutil.which("cargo") is None:
        return {"error": "cargo not found"}
    res: dict[str, Any] = {}
    # The qp bench prints its one-pass distributions before criterion's runs; a filter
    # that matches no benchmark keeps just that.
    text = cargo_bench(["--bench", "qp", "--", "--exact", "none"])
    for fig in ("fig3", "fig7"):
        block = text.split(f"== {fig}, dt = 1 ms")[1].split("==")[0]
        for key, label in (("PC", "pc"), ("Clarabel", "clarabel")):
            m = re.search(rf"{key} time \(ns\): median (\d+) p99 (\d+)", block)
            assert m, block
            res[f"qp_{label}_{fig}"] = {"median": float(m[1]), "p99": float(m[2])}
    crit = ["--warm-up-time", "1", "--measurement-time", "3", "--noplot"]
    for bench, name in (
        ("step", "step/pa10_fig3_sequence"),
        ("kinematics", "kinematics/pa10_tool/fk_jacobian_jdot_matrix"),
    ):
        text = cargo_bench(["--bench", bench, "--", "--exact", name, *crit])
        m = re.search(r"time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]", text)
        assert m, text
        scale = {"ns": 1.0, "µs": 1e3, "us": 1e3, "ms": 1e6}[m[2]]
        res[name] = {"mean": float(m[1]) * scale}
    return res


# ---------------------------------------------------------------------- environment


def environment() -> dict[str, str]:
    cpu = platform.processor() or "?"
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for dist in (
        "aloa",
        "numpy",
        "scipy",
        "quadprog",
        "daqp",
        "proxsuite",
        "osqp",
        "clarabel",
        "pin",
        "roboticstoolbox-python",
        "qpsolvers",
    ):
        try:
            versions[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            versions[dist] = "not installed"
    rustc = "?"
    if shutil.which("rustc"):
        rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    return {
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "cpu": f"{cpu}, {os.cpu_count()} logical cores",
        "os": platform.platform(),
        "python": platform.python_version(),
        "rustc": rustc.strip(),
        "commit": commit or "?",
        "versions": ", ".join(f"{k} {v}" for k, v in versions.items()),
    }


# ---------------------------------------------------------------------- the report


def ratio(x: float, base: float) -> str:
    return f"{x / base:.2f}x" if x / base < 10 else f"{x / base:.0f}x"


def render(env, load, qp, kin, step, neo, rust, reps, runs) -> str:
    L: list[str] = []
    w = L.append

    def row(*cells: object) -> None:
        w("| " + " | ".join(str(c) for c in cells) + " |")

    w("# aloa against its peers")
    w("")
    w("Written by `python benches/compare_peers.py` (one process, one run); times in µs per")
    w("call. Python-level numbers include each library's Python call overhead, aloa's too;")
    w('the "in Rust" rows are the same work without it (`cargo bench`, same machine, same')
    w("run, right after the Python part).")
    w("")
    w("## Environment")
    w("")
    for k in ("date", "cpu", "os", "python", "rustc", "commit", "versions"):
        w(f"- {k}: {env[k]}")
    w(f"- load average (1, 5, 15 min) at start: {load[0]}; at end: {load[1]}")
    w(f"- repetitions: {reps} timed passes over each input sequence after a warm-up pass")
    w("")

    w("## QP: the controller's QPs along fig3 and fig7 (dt = 1 ms)")
    w("")
    for fig, r in qp.items():
        rows = r["rows"]
        w(
            f"**{fig}**: {len(rows)} QPs, n = 8, 3 equalities, 16 bounds, "
            f"{rows.min()}-{rows.max()} obstacle rows ({(rows > 0).mean():.0%} with at least "
            "one)."
        )
        w("")
        w("| solver | median | p99 | median / aloa warm | max \\|Δx\\|∞ vs aloa | > 1e-6 |")
        w("|---|---:|---:|---:|---:|---:|")
        base = r["solvers"]["aloa.QpSolver (PC, warm)"]["median"]
        for label, s in r["solvers"].items():
            w(
                f"| {label} | {fmt_us(s['median'])} | {fmt_us(s['p99'])} | "
                f"{ratio(s['median'], base)} | {s['max_dx']:.1e} | {s['mismatches']} |"
            )
        if "error" not in rust:
            for label in ("pc", "clarabel"):
                s = rust[f"qp_{label}_{fig}"]
                name = "PcSolver, warm" if label == "pc" else "ClarabelOracle"
                w(
                    f"| in Rust: {name} (`cargo bench --bench qp`) | {fmt_us(s['median'])} | "
                    f"{fmt_us(s['p99'])} | {ratio(s['median'], base)} | - | - |"
                )
        w("")
    w("How each is called (inputs converted to its format before timing):")
    w("")
    first = next(iter(qp.values()))["solvers"]
    for label, s in first.items():
        w(f"- {label}: {s['how']}")
    w("")

    w("## Kinematics: tip position + Jacobian + J̇ (assets/pa10.urdf, 8 joints)")
    w("")
    w("At the 10 001 states of the fig3 run.")
    w("")
    w("| library | median | p99 | median / aloa | max \\|Δ\\| vs aloa |")
    w("|---|---:|---:|---:|---:|")
    base = kin["aloa"]["median"]
    for label, s in kin.items():
        gap = f"{s['max_dx']:.1e}" if "max_dx" in s else "-"
        row(label, fmt_us(s["median"]), fmt_us(s["p99"]), ratio(s["median"], base), gap)
    if "error" not in rust:
        s = rust["kinematics/pa10_tool/fk_jacobian_jdot_matrix"]
        row("in Rust: aloa (criterion mean)", fmt_us(s["mean"]), "-", ratio(s["mean"], base), "-")
    w("")
    for label, s in kin.items():
        w(f"- {label}: {s['how']}")
    w("")

    w("## Whole control step")
    w("")
    w("| controller | median | p99 | median / aloa |")
    w("|---|---:|---:|---:|")
    base = step["median"]
    row("aloa `Controller.step`, fig3", fmt_us(step["median"]), fmt_us(step["p99"]), "1.00x")
    if "error" not in rust:
        s = rust["step/pa10_fig3_sequence"]
        row(
            "in Rust: `Controller::step`, fig3 (criterion mean)",
            fmt_us(s["mean"]),
            "-",
            ratio(s["mean"], base),
        )
    if "error" in neo:
        w(f"| NEO (roboticstoolbox-python) | {neo['error']} | | |")
    else:
        for key, label in (("step", "NEO step, Panda example"), ("qp", "NEO's QP solve alone")):
            s = neo[key]
            row(label, fmt_us(s["median"]), fmt_us(s["p99"]), ratio(s["median"], base))
    w("")
    rows = step["rows"]
    w(
        f"- aloa: {step['how']}; {len(rows)} steps, {rows.min()}-{rows.max()} obstacle rows; "
        "kinematics, distances (4 link segments x 4 window edges), eq. 6/5/13 and the QP in "
        "one call."
    )
    if "error" not in neo:
        r = neo["rows"]
        w(
            f"- NEO: {neo['how']}; {neo['steps']} steps at dt = 10 ms, {r.min()}-{r.max()} "
            f"collision rows (median {np.median(r):.0f}) besides its 13 joint-damper rows. The "
            "spheres' motion (the simulator's part) is not timed."
        )
    w("")

    w("## Goals")
    w("")
    w("| goal | measured | verdict |")
    w("|---|---|---|")
    for fig, r in qp.items():
        peers = {k: v for k, v in r["solvers"].items() if not k.startswith("aloa")}
        fastest = min(peers, key=lambda k: peers[k]["median"])
        t_step = step["median"]
        t_peer = peers[fastest]["median"]
        w(
            f"| aloa's whole step faster than any peer's QP solve alone ({fig}) | step "
            f"{fmt_us(t_step)} µs vs {fastest} {fmt_us(t_peer)} µs: "
            f"{ratio(t_step, t_peer)} | {'met' if t_step < t_peer else 'missed'} |"
        )
        t_warm = r["solvers"]["aloa.QpSolver (PC, warm)"]["median"]
        t_cold = r["solvers"]["aloa.solve_qp (PC, cold)"]["median"]
        for name, t in (("warm", t_warm), ("cold", t_cold)):
            w(
                f"| aloa's QP solve ({name}) faster than every Python QP solver ({fig}) | "
                f"{fmt_us(t)} µs vs {fastest} {fmt_us(t_peer)} µs: {ratio(t, t_peer)} | "
                f"{'met' if t < t_peer else 'missed'} |"
            )
    if "Pinocchio" in kin:
        t, tp = kin["aloa"]["median"], kin["Pinocchio"]["median"]
        w(
            f"| aloa kinematics within 1.5x of Pinocchio's | {fmt_us(t)} µs vs "
            f"{fmt_us(tp)} µs: {ratio(t, tp)} | {'met' if t <= 1.5 * tp else 'missed'} |"
        )
    w("")
    w("## Runs")
    w("")
    for fig, run in runs.items():
        s = run["summary"]
        w(
            f"- {fig}: max tracking error {s['max_error']:.3e} m, collisions "
            f"{s['collision_intervals'] or 'none'}, limits respected: {s['limits_respected']}"
        )
    w("")
    return "\n".join(L)


def kept_notes() -> str:
    if RESULTS.exists():
        text = RESULTS.read_text()
        if NOTES_BEGIN in text and NOTES_END in text:
            return text[text.index(NOTES_BEGIN) : text.index(NOTES_END) + len(NOTES_END)]
    return f"{NOTES_BEGIN}\n## Notes\n\n(none yet)\n{NOTES_END}"


#: Sections other scripts write into RESULTS.md (between their markers), kept as they are.
KEPT_SECTIONS = (
    ("<!-- scale:begin -->", "<!-- scale:end -->"),  # benches/plot_scale.py
    ("<!-- campaign:begin -->", "<!-- campaign:end -->"),  # benches/campaign_scale.py
)


def kept_sections() -> str:
    text = RESULTS.read_text() if RESULTS.exists() else ""
    out = ""
    for begin, end in KEPT_SECTIONS:
        if begin in text and end in text:
            out += "\n" + text[text.index(begin) : text.index(end) + len(end)] + "\n"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=3, help="timed passes per input sequence")
    ap.add_argument("--quick", action="store_true", help="one pass, fewer NEO steps, no Rust")
    ap.add_argument("--no-rust", action="store_true", help="skip the cargo bench part")
    ap.add_argument("--neo-steps", type=int, default=200, help="NEO steps at dt = 10 ms")
    ap.add_argument("--out", type=pathlib.Path, default=RESULTS)
    a = ap.parse_args(argv)
    reps = 1 if a.quick else a.reps
    neo_steps = 60 if a.quick else a.neo_steps
    t0 = time.perf_counter()
    load0 = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load average {load0}", flush=True)

    runs = {}
    for fig in ("fig3", "fig7"):
        runs[fig] = replay(fig)
        print(f"recorded {fig}: {len(runs[fig]['qps'])} QPs", flush=True)
    qp = bench_qps(runs, reps)
    kin = bench_kinematics(runs["fig3"]["states"], reps)
    print("  kinematics", {k: fmt_us(v["median"]) for k, v in kin.items()}, flush=True)
    step = bench_aloa_step(runs["fig3"], reps)
    print(f"  aloa step {fmt_us(step['median'])} us", flush=True)
    neo = bench_neo(reps, neo_steps)
    print("  neo", {k: fmt_us(neo[k]["median"]) for k in ("step", "qp") if k in neo}, flush=True)
    rust = {"error": "skipped"} if a.quick or a.no_rust else bench_rust()
    load1 = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    env = environment()
    text = render(env, (load0, load1), qp, kin, step, neo, rust, reps, runs)
    text += "\n" + kept_notes() + "\n"
    text += kept_sections()
    a.out.write_text(text)
    print(f"wrote {a.out} in {time.perf_counter() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
