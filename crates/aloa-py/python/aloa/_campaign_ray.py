"""A campaign fanned out over a Ray cluster: batches of scenes as Ray tasks, their records
gathered in order and counted into the table the local run gives.

A run is a pure function of the robot, the path, the scene index (with the seed) and the
settings, and the robot and paths pickle exactly, so a batch computed on any machine gives
the records a local run gives. Each batch rebuilds the campaign (its free motions: a few
path simulations), so batches are sized to make that small against their runs.
"""

from __future__ import annotations

import math
from typing import Any

from ._aloa import Robot, campaign_table, run_campaign

# Scenes per batch when none is given: at least this many (a batch's set-up, the free
# motions, costs about as much as two or three scenes), and about four batches per CPU
# of the cluster so that faster nodes take more.
MIN_BATCH = 16
BATCHES_PER_CPU = 4


def _ray() -> Any:
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("a campaign on Ray needs ray: pip install 'aloa[ray]'") from e
    return ray


def _batch(robot: Robot, start: int, stop: int, kwargs: dict[str, Any]) -> dict[str, Any]:
    """One batch, on a Ray worker: the records of scenes ``start..stop``."""
    return run_campaign(robot, scene_range=(start, stop), workers=1, **kwargs)


def batch_size(scenes: int, cpus: float) -> int:
    """The default batch: ``max(MIN_BATCH, ceil(scenes / (BATCHES_PER_CPU * cpus)))``."""
    return max(MIN_BATCH, math.ceil(scenes / max(1.0, BATCHES_PER_CPU * cpus)))


def run_on_ray(
    robot: Robot,
    address: str,
    batch: int | None,
    progress: Any,
    kwargs: dict[str, Any],
) -> dict[str, Any]:
    """The campaign of ``run_campaign(robot, **kwargs)`` on the Ray cluster at ``address``
    (``"local"``: a Ray started here; a Ray already initialised in this process is used as
    it is), in batches of ``batch`` scenes. Ctrl-C cancels the batches not finished and
    keeps the ones that did."""
    ray = _ray()
    if not ray.is_initialized():
        ray.init(address=None if address == "local" else address)
    scenes = int(kwargs["scenes"])
    if batch is None:
        batch = batch_size(scenes, float(ray.cluster_resources().get("CPU", 1.0)))
    # Settings are checked here, before anything is sent: a bad argument fails fast.
    head = run_campaign(robot, **dict(kwargs, scenes=scenes), scene_range=(0, 0))
    per_scene = len(head["schemes"])
    remote = ray.remote(num_cpus=1)(_batch)
    robot_ref = ray.put(robot)
    bounds = [(lo, min(lo + batch, scenes)) for lo in range(0, scenes, batch)]
    pending = {remote.remote(robot_ref, lo, hi, kwargs): i for i, (lo, hi) in enumerate(bounds)}
    done: dict[int, dict[str, Any]] = {}
    interrupted = False
    total = scenes * per_scene
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                done[pending.pop(ref)] = ray.get(ref)
            if progress is not None:
                progress(sum(len(b["runs"]) for b in done.values()), total)
    except KeyboardInterrupt:
        interrupted = True
        for ref in pending:
            ray.cancel(ref, force=True)
    runs = [run for i in sorted(done) for run in done[i]["runs"]]
    table = campaign_table(head["schemes"], head["paths"], runs, head["d_inner"])
    return dict(
        head,
        runs=runs,
        runs_done=len(runs),
        interrupted=interrupted and len(runs) < total,
        table=table["table"],
        markdown=table["markdown"],
        scene_range=(0, scenes),
        workers=1,
        ray={"address": address, "batch": batch, "batches": len(bounds)},
    )
