"""A campaign over Ray (a local Ray of 2 CPUs): batches of scenes as Ray tasks give the local
records in the local order and the local table; progress counts the batches' runs; Ctrl-C
cancels the batches not finished and keeps, as their local records, those that did."""

from __future__ import annotations

import pytest
import ray

import aloa

ROBOT = aloa.Robot.pa10()
KW = dict(scenes=5, seed=11, schemes=("cbf", "aloa"), progress=False)


def _strip(runs: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in runs]


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def here() -> dict:
    return aloa.campaign(ROBOT, **KW)


def test_ray_gives_the_local_records_and_table(local_ray, here: dict) -> None:
    seen: list[int] = []
    there = aloa.campaign(
        ROBOT, **dict(KW, progress=lambda d, t: seen.append(d)), ray="local", batch=2
    )
    assert there["ray"] == {"address": "local", "batch": 2, "batches": 3}
    assert _strip(there["runs"]) == _strip(here["runs"])
    assert there["table"] == here["table"] and there["markdown"] == here["markdown"]
    assert not there["interrupted"] and there["runs_done"] == 10
    assert sorted(seen) == seen and seen[-1] == 10
    with pytest.raises(ValueError, match="batch"):
        aloa.campaign(ROBOT, **KW, ray="local", batch=0)
    with pytest.raises(ValueError, match="workers"):
        aloa.campaign(ROBOT, **KW, ray="local", workers=2)


def test_ctrl_c_on_ray_keeps_the_finished_batches(local_ray, here: dict) -> None:
    heard: list[int] = []

    def ctrl_c(done: int, total: int) -> None:
        heard.append(done)
        raise KeyboardInterrupt

    r = aloa.campaign(ROBOT, **dict(KW, progress=ctrl_c), ray="local", batch=1)
    assert r["interrupted"] and heard == [2]
    # Five batches of one scene (two runs each) on two CPUs: the first one back was kept,
    # the others were cancelled, and whatever else finished is whole batches.
    assert 2 <= r["runs_done"] == len(r["runs"]) < 10 and r["runs_done"] % 2 == 0
    by_key = {(s["scene"], s["scheme"]): s for s in _strip(here["runs"])}
    assert all(by_key[(k["scene"], k["scheme"])] == k for k in _strip(r["runs"]))
    assert sum(row["runs"] for row in r["table"].values()) == r["runs_done"]
