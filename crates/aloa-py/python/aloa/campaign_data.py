"""A campaign's results as data: one row per run (Arrow, Parquet, pandas) and the histogram
of minimum distances per scheme.

Each row holds what the run is a function of — the robot, the campaign's ``seed``, the
``scene`` index (scene ``i`` of a seed is always the same scene), its ``spheres``, the
``path``, the ``scheme`` and every shared setting (``setting_<name>`` columns: ``dt``,
``d_inner``, ...) — and what it did: ``min_distance`` (m) and ``min_distance_time`` (s),
``free_clearance``, ``max_error``, the limit excesses, ``steps``, one ``status_<name>``
count per step status, ``penetrated`` and ``under_d_inner``, and ``wall_time_s``.

>>> import aloa, aloa.campaign_data as data
>>> result = aloa.campaign(aloa.Robot.pa10(), scenes=2, schemes=("man",), progress=False)
>>> table = data.to_arrow(result)  # doctest: +SKIP
>>> table.to_pandas().groupby("scheme").min_distance.median()  # doctest: +SKIP

Needs pyarrow (``pip install 'aloa[data]'``); the histogram needs matplotlib.
"""

from __future__ import annotations

import io
import math
import os
from typing import Any

from . import _atomic
from ._aloa import STEP_STATUSES

__all__ = ["STATUS_NAMES", "plot_min_distances", "to_arrow", "write_parquet"]

# Every step status, in the core's order: one count column each.
STATUS_NAMES: tuple[str, ...] = tuple(STEP_STATUSES)

_OUTCOME_COLUMNS = (
    "min_distance",
    "min_distance_time",
    "free_clearance",
    "max_error",
    "q_excess",
    "dq_excess",
    "ddq_excess",
)


def _pyarrow() -> Any:
    try:
        import pyarrow
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("campaign data needs pyarrow: pip install 'aloa[data]'") from e
    return pyarrow


def _check(result: Any) -> None:
    if not isinstance(result, dict) or not isinstance(result.get("runs"), list):
        raise TypeError("result: expected the dict aloa.campaign returns")
    for key in ("robot", "seed", "d_inner", "settings"):
        if key not in result:
            raise ValueError(f"result: no {key!r} (expected the dict aloa.campaign returns)")


def to_arrow(result: dict[str, Any]) -> Any:
    """The runs of a :func:`aloa.campaign` result as a ``pyarrow.Table``, one row per run
    (module documentation), in the result's order."""
    _check(result)
    pa = _pyarrow()
    runs = result["runs"]
    d_inner = float(result["d_inner"])
    unknown = {s for r in runs for s in r["status_counts"]} - set(STATUS_NAMES)
    if unknown:
        raise ValueError(f"result: unknown step statuses {sorted(unknown)}")
    columns: dict[str, Any] = {
        "robot": pa.array([result["robot"]] * len(runs), pa.string()),
        "seed": pa.array([int(result["seed"])] * len(runs), pa.uint64()),
        "scene": pa.array([int(r["scene"]) for r in runs], pa.int64()),
        "spheres": pa.array(
            [[[float(x) for x in s] for s in r["spheres"]] for r in runs],
            pa.list_(pa.list_(pa.float64(), 4)),
        ),
        "path": pa.array([r["path"] for r in runs], pa.string()),
        "scheme": pa.array([r["scheme"] for r in runs], pa.string()),
    }
    for name, value in result["settings"].items():
        columns[f"setting_{name}"] = pa.array([value] * len(runs))
    for name in _OUTCOME_COLUMNS:
        columns[name] = pa.array([float(r[name]) for r in runs], pa.float64())
    columns["steps"] = pa.array([int(r["steps"]) for r in runs], pa.int64())
    for status in STATUS_NAMES:
        columns[f"status_{status}"] = pa.array(
            [int(r["status_counts"].get(status, 0)) for r in runs], pa.int64()
        )
    columns["penetrated"] = pa.array([r["min_distance"] < 0 for r in runs], pa.bool_())
    columns["under_d_inner"] = pa.array([r["min_distance"] < d_inner for r in runs], pa.bool_())
    columns["wall_time_s"] = pa.array([float(r["wall_time_s"]) for r in runs], pa.float64())
    metadata = {
        "aloa.campaign.interrupted": str(bool(result.get("interrupted", False))),
        "aloa.campaign.scenes": str(result.get("scenes", "")),
        "aloa.campaign.d_inner": repr(d_inner),
    }
    return pa.table(columns).replace_schema_metadata(metadata)


def write_parquet(result: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Writes :func:`to_arrow` of ``result`` to the Parquet file ``path`` (atomically:
    an interrupted write leaves any earlier file whole). Load it with
    ``pandas.read_parquet(path)`` or ``pyarrow.parquet.read_table(path)``."""
    table = to_arrow(result)
    import pyarrow.parquet as pq

    buf = io.BytesIO()
    pq.write_table(table, buf)
    _atomic.write_bytes(path, buf.getvalue())


def plot_min_distances(result: dict[str, Any], png: str | os.PathLike[str], bins: int = 40) -> None:
    """Draws the histogram of the runs' minimum distances, one per scheme on shared bins,
    with ``0`` (contact) and ``d_inner`` marked, to the image ``png``."""
    _check(result)
    if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= 10_000:
        raise ValueError(f"bins: expected a count in [1, 10000], got {bins!r}")
    try:
        import matplotlib
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("the histogram needs matplotlib: pip install 'aloa[plot]'") from e
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    by_scheme: dict[str, list[float]] = {}
    for r in result["runs"]:
        if math.isfinite(r["min_distance"]):
            by_scheme.setdefault(r["scheme"], []).append(100.0 * r["min_distance"])
    d_inner = 100.0 * float(result["d_inner"])
    values = [v for vs in by_scheme.values() for v in vs]
    low = min([*values, 0.0, d_inner])
    high = max([*values, 0.0, d_inner])
    edges = [low + (high - low) * k / bins for k in range(bins + 1)] if high > low else bins
    fig, ax = plt.subplots(figsize=(7, 4))
    try:
        for scheme, vs in by_scheme.items():
            ax.hist(vs, bins=edges, histtype="step", linewidth=1.6, label=f"{scheme} ({len(vs)})")
        ax.axvline(0.0, color="black", linewidth=0.8)
        ax.axvline(d_inner, color="grey", linestyle="--", linewidth=0.8, label="d_inner")
        ax.set_xlabel("minimum link-obstacle distance of a run (cm)")
        ax.set_ylabel("runs")
        head = f"{result['robot']}: {len(result['runs'])} runs, seed {result['seed']}"
        if result.get("interrupted"):
            head += " (interrupted)"
        ax.set_title(head)
        ax.legend()
        fig.tight_layout()
        out = os.fspath(png)
        with _atomic.replacing(out) as tmp:
            fig.savefig(tmp, dpi=110, format=os.path.splitext(out)[1].lstrip(".").lower() or "png")
    finally:
        plt.close(fig)
