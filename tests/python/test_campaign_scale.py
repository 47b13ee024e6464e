"""A campaign on every core and as data: ``workers=N`` gives the serial records in the serial
order, Ctrl-C on a pool keeps what finished (each kept run its serial record), the Parquet
file holds one row per run that pandas reads back equal to the records, and ``aloa campaign
--workers 2 --plot`` writes the Parquet file and the histogram."""

from __future__ import annotations

import json

import pandas as pd
import pytest

import aloa
from aloa import campaign_data, cli

ROBOT = aloa.Robot.pa10()
KW = dict(scenes=4, seed=11, schemes=("cbf", "aloa"), progress=False)


def _strip(runs: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in runs]


@pytest.fixture(scope="module")
def serial() -> dict:
    return aloa.campaign(ROBOT, **KW)


def test_a_pool_gives_the_serial_records_in_order(serial: dict) -> None:
    seen: list[int] = []
    pooled = aloa.campaign(ROBOT, **dict(KW, progress=lambda d, t: seen.append(d)), workers=2)
    assert pooled["workers"] == 2 and not pooled["interrupted"]
    assert _strip(pooled["runs"]) == _strip(serial["runs"])
    assert pooled["table"] == serial["table"] and pooled["markdown"] == serial["markdown"]
    # Each count once, in order, up to the total.
    assert seen == list(range(1, 9))


def test_ctrl_c_on_a_pool_keeps_what_finished(serial: dict) -> None:
    def stop_at_two(done: int, total: int) -> None:
        if done >= 2:
            raise KeyboardInterrupt

    r = aloa.campaign(ROBOT, **dict(KW, progress=stop_at_two), workers=2)
    assert r["interrupted"]
    # The runs under way finish and nothing new starts. The loop that hears of finished runs
    # can lag behind the pool on a loaded machine, so "one more per worker" is not a bound:
    # only "what was counted is kept, and not everything ran".
    assert 2 <= r["runs_done"] == len(r["runs"]) < 8
    by_key = {(s["scene"], s["scheme"]): s for s in _strip(serial["runs"])}
    assert all(by_key[(k["scene"], k["scheme"])] == k for k in _strip(r["runs"]))
    assert sum(row["runs"] for row in r["table"].values()) == r["runs_done"]


def test_workers_are_checked() -> None:
    for bad in (-1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="workers"):
            aloa.campaign(ROBOT, scenes=1, schemes=("man",), progress=False, workers=bad)


def test_the_parquet_file_is_one_row_per_run(serial: dict, tmp_path) -> None:
    path = tmp_path / "runs.parquet"
    campaign_data.write_parquet(serial, path)
    df = pd.read_parquet(path)
    runs = serial["runs"]
    assert len(df) == len(runs) == 8
    assert list(df["scene"]) == [r["scene"] for r in runs]
    assert list(df["scheme"]) == [r["scheme"] for r in runs]
    assert list(df["min_distance"]) == [r["min_distance"] for r in runs]
    assert list(df["max_error"]) == [r["max_error"] for r in runs]
    assert (df["seed"] == 11).all() and (df["robot"] == ROBOT.name).all()
    assert [[list(s) for s in cell] for cell in df["spheres"]] == [r["spheres"] for r in runs]
    # Every shared setting, as the runs took it.
    assert (df["setting_dt"] == 0.01).all()
    assert (df["setting_d_inner"] == serial["d_inner"]).all()
    assert "setting_barrier_rate" in df and "setting_scheme" not in df
    # The status counts add up to the steps.
    statuses = [f"status_{s}" for s in aloa.STEP_STATUSES]
    assert (df[statuses].sum(axis=1) == df["steps"]).all()
    assert list(df["under_d_inner"]) == [r["min_distance"] < serial["d_inner"] for r in runs]
    # A rebuilt run from its row alone: the scene and the path give the recorded outcome.
    row = df[df["scheme"] == "aloa"].iloc[1]
    scene = aloa.Scene([aloa.Sphere(s[:3], s[3]) for s in row["spheres"]])
    traj = aloa.simulate(ROBOT, scene, path=row["path"], scheme="aloa", dt=row["setting_dt"])
    assert traj.summary()["min_distance"] == pytest.approx(row["min_distance"], abs=1e-12)


def test_data_refuses_what_is_not_a_campaign_result(tmp_path) -> None:
    with pytest.raises(TypeError, match="result"):
        campaign_data.to_arrow([1, 2])
    with pytest.raises(ValueError, match="settings"):
        campaign_data.to_arrow({"runs": [], "robot": "x", "seed": 0, "d_inner": 0.05})


def test_the_command_line_writes_parquet_and_the_histogram(tmp_path, capsys) -> None:
    out = tmp_path / "c"
    args = ["campaign", "--scenes", "2", "--schemes", "cbf,man", "--workers", "2", "--plot"]
    assert cli.main([*args, "--out", str(out)]) == 0
    capsys.readouterr()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["files"] == [
        "campaign.md",
        "campaign.json",
        "campaign.parquet",
        "campaign.png",
        "summary.json",
    ]
    df = pd.read_parquet(out / "campaign.parquet")
    saved = json.loads((out / "campaign.json").read_text())
    assert list(df["min_distance"]) == [r["min_distance"] for r in saved["runs"]]
    assert (out / "campaign.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
