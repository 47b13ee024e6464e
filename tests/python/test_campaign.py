"""aloa.campaign and ``aloa campaign``: seeded scenes that keep their promises (1-3 spheres of
2-10 cm, none near the start), each run rebuilt through the public API gives the recorded
outcome, the table counts what the runs did, Ctrl-C keeps what finished."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import aloa
from aloa import cli

ROBOT = aloa.Robot.pa10()


@pytest.fixture(scope="module")
def small() -> dict:
    return aloa.campaign(ROBOT, scenes=6, seed=3, progress=False)


def test_the_result_is_the_table_and_every_run(small: dict) -> None:
    assert small["schemes"] == ["cbf", "aloa", "man"]
    assert small["paths"] == ["circle", "tricuspid", "rhodonea"]
    assert small["runs_done"] == 18 and not small["interrupted"]
    assert len(small["runs"]) == 18
    for scheme, row in small["table"].items():
        runs = [r for r in small["runs"] if r["scheme"] == scheme]
        assert row["runs"] == len(runs) == 6
        d_inner = small["d_inner"]
        # The shares are the runs' own outcomes, counted.
        assert row["penetrated"] == pytest.approx(np.mean([r["min_distance"] < 0 for r in runs]))
        assert row["under_d_inner"] == pytest.approx(
            np.mean([r["min_distance"] < d_inner for r in runs])
        )
        assert row["min_distance_worst"] == min(r["min_distance"] for r in runs)
        assert row["lost_track"] == pytest.approx(np.mean([r["max_error"] > 1e-3 for r in runs]))
        clear = [r for r in runs if r["free_clearance"] >= d_inner]
        assert row["clear_runs"] == len(clear)
        assert sum(row["status_shares"].values()) == pytest.approx(1.0)
    assert "| cbf |" in small["markdown"]


def test_a_seed_names_the_scenes(small: dict) -> None:
    again = aloa.campaign(ROBOT, scenes=6, seed=3, progress=False)
    assert again["runs"] == small["runs"] or all(
        {k: v for k, v in a.items() if k != "wall_time_s"}
        == {k: v for k, v in b.items() if k != "wall_time_s"}
        for a, b in zip(again["runs"], small["runs"])
    )
    other = aloa.campaign(ROBOT, scenes=6, seed=4, schemes=("man",), progress=False)
    assert [r["spheres"] for r in other["runs"]] != [
        r["spheres"] for r in small["runs"] if r["scheme"] == "man"
    ]


def test_scenes_keep_their_promises(small: dict) -> None:
    q0 = ROBOT.q0
    for run in small["runs"]:
        spheres = run["spheres"]
        assert 1 <= len(spheres) <= 3
        scene = aloa.Scene([aloa.Sphere(s[:3], s[3]) for s in spheres])
        assert all(0.02 <= s[3] <= 0.10 for s in spheres)
        # A clear start: every sphere more than d_outer from the arm at home.
        assert scene.min_distance(ROBOT, q0) > 0.12


@pytest.mark.parametrize("index", [0, 4])
def test_a_run_rebuilt_through_the_api_gives_the_record(small: dict, index: int) -> None:
    for scheme in ("cbf", "aloa"):
        rec = next(r for r in small["runs"] if r["scene"] == index and r["scheme"] == scheme)
        scene = aloa.Scene([aloa.Sphere(s[:3], s[3]) for s in rec["spheres"]])
        traj = aloa.simulate(ROBOT, scene, path=rec["path"], scheme=scheme, dt=0.01)
        s = traj.summary()
        assert s["min_distance"] == pytest.approx(rec["min_distance"], abs=1e-12)
        assert s["max_error"] == pytest.approx(rec["max_error"], abs=1e-12)


def test_ctrl_c_keeps_what_finished() -> None:
    def stop_at_four(done: int, total: int) -> None:
        if done == 4:
            raise KeyboardInterrupt

    r = aloa.campaign(ROBOT, scenes=5, schemes=("man", "aloa"), progress=stop_at_four)
    assert r["interrupted"] and r["runs_done"] == 4 and len(r["runs"]) == 4
    assert sum(row["runs"] for row in r["table"].values()) == 4


def test_other_errors_of_the_progress_callback_propagate() -> None:
    def broken(done: int, total: int) -> None:
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        aloa.campaign(ROBOT, scenes=2, schemes=("man",), progress=broken)


def test_bad_arguments_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match="scheme"):
        aloa.campaign(ROBOT, scenes=1, schemes=("nope",), progress=False)
    with pytest.raises(ValueError, match="dt"):
        aloa.campaign(ROBOT, scenes=1, dt=-1.0, progress=False)
    with pytest.raises(ValueError, match="radius"):
        aloa.campaign(ROBOT, scenes=1, radius=(0.1, 0.01), progress=False)
    with pytest.raises(ValueError, match="path"):
        aloa.campaign(ROBOT, scenes=1, paths=("spiral",), progress=False)
    with pytest.raises(TypeError, match="unexpected keyword"):
        aloa.campaign(ROBOT, scenes=1, progress=False, bogus=1)


def test_the_command_line_prints_and_saves_the_table(tmp_path, capsys) -> None:
    out = tmp_path / "c"
    code = cli.main(["campaign", "--scenes", "2", "--schemes", "cbf,man", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "| cbf |" in printed and "| man |" in printed
    saved = json.loads((out / "campaign.json").read_text())
    assert saved["runs_done"] == 4 and set(saved["table"]) == {"cbf", "man"}
    assert (out / "campaign.md").read_text().strip() in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["files"][-1] == "summary.json" and not summary["interrupted"]
    assert math.isfinite(saved["table"]["cbf"]["min_distance_worst"])
