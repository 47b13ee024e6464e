"""aloa.simulate, aloa.Trajectory and aloa.scenario end to end, with the paper's outcomes."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import aloa

DT = 0.01  # the reference prototype's step; the outcomes of SPEC §7 hold at it


@pytest.fixture(scope="module")
def fig3(pa10, window):
    return aloa.simulate(pa10, window, path="circle", scheme="aloa", duration=10.0, dt=DT)


@pytest.fixture(scope="module")
def fig2(pa10, window):
    return aloa.simulate(pa10, window, path="circle", scheme="man", duration=10.0, dt=DT)


def test_fig3_aloa_avoids_the_window_within_limits(fig3):
    s = fig3.summary()
    assert s["collision_intervals"] == []
    assert s["limits_respected"]
    assert s["min_distance"] >= 0.05
    assert s["final_distance"] > 0.12  # SPEC §7: d_m grows and ends above d_outer
    assert s["max_error"] < 1e-3
    assert s["status_counts"]["solved"] == s["steps"] == len(fig3) == 1001


def test_fig2_man_collides_when_the_paper_says(fig2):
    s = fig2.summary()
    assert s["min_distance"] < 0.05
    assert len(s["collision_intervals"]) == 1
    t0, t1 = s["collision_intervals"][0]
    assert abs(t0 - 2.52) <= 0.5 and abs(t1 - 3.84) <= 0.5
    d = fig2.min_distance
    inside = (fig2.t >= t0) & (fig2.t <= t1)
    assert (d[inside] < 0.05).all() and d.min() == pytest.approx(s["min_distance"])


def test_trajectory_arrays_have_the_documented_shapes(fig3, pa10):
    n = len(fig3)
    assert fig3.dof == 8 and fig3.dt == DT
    np.testing.assert_allclose(fig3.t, np.arange(n) * DT, atol=1e-12)
    for name in ("q", "dq", "ddq"):
        a = getattr(fig3, name)
        assert a.shape == (n, 8) and a.dtype == np.float64
    for name in ("tip", "reference"):
        assert getattr(fig3, name).shape == (n, 3)
    for name in ("error", "min_distance", "residual"):
        assert getattr(fig3, name).shape == (n,)
    assert fig3.iterations.shape == fig3.active_pairs.shape == (n,)
    assert len(fig3.status) == n and set(fig3.status) == {"solved"}
    np.testing.assert_allclose(fig3.q[0], pa10.q0)
    np.testing.assert_allclose(fig3.tip[0], pa10.tip_position(pa10.q0), atol=1e-12)
    np.testing.assert_allclose(fig3.error, np.linalg.norm(fig3.tip - fig3.reference, axis=1))
    # SPEC §6 integration: q_{k+1} = q_k + dq_k dt + 1/2 ddq_k dt^2.
    q, dq, ddq = fig3.q, fig3.dq, fig3.ddq
    np.testing.assert_allclose(q[1:], q[:-1] + dq[:-1] * DT + 0.5 * ddq[:-1] * DT**2, atol=1e-12)
    np.testing.assert_allclose(dq[1:], dq[:-1] + ddq[:-1] * DT, atol=1e-12)
    np.testing.assert_allclose(fig3.tip[-1], pa10.tip_position(q[-1]), atol=1e-12)


def test_record_arrays_are_shared_and_read_only(fig3):
    assert fig3.q is fig3.q and fig3.t is fig3.t
    with pytest.raises(ValueError, match="read-only"):
        fig3.q[0, 0] = 1.0
    mine = fig3.q.copy()
    mine[0, 0] = 1.0
    assert fig3.q[0, 0] != 1.0


def test_summary_has_every_documented_field(fig3):
    s = fig3.summary()
    for key in (
        "max_error",
        "min_distance",
        "collision_intervals",
        "limits_respected",
        "max_iterations",
        "wall_time_s",
        "steps",
        "final_distance",
        "min_distance_time",
        "q_violations",
        "dq_violations",
        "ddq_violations",
        "max_dq_jump",
        "iterations_median",
        "iterations_p99",
        "iterations_max",
        "status_counts",
        "failed_steps",
    ):
        assert key in s, key
    assert s["max_error"] == pytest.approx(fig3.error.max())
    assert s["max_iterations"] == fig3.iterations.max()
    assert s["failed_steps"] == 0
    # A stricter collision threshold is a parameter of the summary, not of the run.
    assert fig3.summary(d_inner=0.2)["collision_intervals"]


def test_trajectory_knows_what_produced_it(fig3):
    assert fig3.robot.dof == 8 and len(fig3.scene) == 1
    assert fig3.path.kind == "circle" and fig3.settings["scheme"] == "aloa"


def test_path_objects_initial_state_and_settings_are_used(pa10, point_scene):
    q0 = pa10.q0 + 0.01
    traj = aloa.simulate(
        pa10,
        point_scene,
        path=aloa.paths.tricuspid(a=0.03, duration=2.0),
        q0=q0,
        dq0=np.zeros(8),
        dt=0.02,
        solver="clarabel",
        alpha=2.0,
    )
    assert len(traj) == 101  # duration defaults to the path's
    np.testing.assert_allclose(traj.q[0], q0)
    assert traj.settings["alpha"] == 2.0 and traj.settings["solver"] == "clarabel"
    assert traj.summary()["limits_respected"]


def test_progress_is_reported_and_reaches_the_total(pa10, window):
    calls = []
    aloa.simulate(pa10, window, duration=2.5, dt=1e-3, progress=lambda d, t: calls.append((d, t)))
    assert calls[-1] == (2501, 2501)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls) and len(calls) >= 3


def test_an_exception_in_the_progress_callback_reaches_the_caller(pa10, window):
    def boom(done, total):
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        aloa.simulate(pa10, window, duration=1.5, dt=1e-3, progress=boom)


def test_an_exception_in_the_progress_callback_stops_the_run_at_once(pa10, window):
    calls = []

    def boom(done, total):
        calls.append(done)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        aloa.simulate(pa10, window, duration=3600.0, dt=1e-3, progress=boom)
    assert calls == [1000]  # stopped at the first report, not after 3.6 million steps


def test_simulation_releases_the_gil(pa10, window):
    done = threading.Event()
    result = {}

    def run():
        result["traj"] = aloa.simulate(pa10, window, duration=10.0, dt=2e-4)
        done.set()

    worker = threading.Thread(target=run)
    start = time.perf_counter()
    worker.start()
    ticks, last, longest_gap = 0, time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        longest_gap = max(longest_gap, now - last)
        last = now
        ticks += 1
    worker.join()
    elapsed = time.perf_counter() - start
    assert len(result["traj"]) == 50001
    # While Rust runs, this thread kept going; with the GIL held it would stall for the
    # whole run (the interpreter cannot switch threads inside a native call).
    assert elapsed > 0.05
    assert longest_gap < max(0.5 * elapsed, 0.02), (longest_gap, elapsed)


def test_scenarios_are_the_papers_eight():
    names = [s.name for s in aloa.scenarios()]
    assert names == [f"fig{i}" for i in range(2, 10)]
    fig2 = aloa.scenario("fig2")
    assert (fig2.scheme, fig2.path, fig2.obstacle) == ("man", "circle", "window")
    assert fig2.paper_collision == (2.52, 3.84) and fig2.paper_max_error == 3.851e-4
    fig9 = aloa.scenario("fig9")
    assert (fig9.scheme, fig9.path, fig9.obstacle) == ("aloa", "rhodonea", "point")
    assert fig9.paper_collision is None and fig9.paper_max_error is None
    assert fig9.reference_path.kind == "rhodonea" and len(fig9.scene) == 1
    assert fig9.settings["scheme"] == "aloa"
    assert "fig9" in repr(fig9)


def test_scenario_simulate_matches_the_explicit_call(fig3):
    traj = aloa.scenario("fig3").simulate(dt=DT)
    np.testing.assert_array_equal(traj.q, fig3.q)
    short = aloa.scenario("fig7").simulate(dt=DT, duration=1.0, kp=30.0)
    assert len(short) == 101 and short.settings["kp"] == 30.0
