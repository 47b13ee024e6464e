"""The growth curve of a control step with the scene: reads the estimates of one
``cargo bench --bench scale`` run, draws ``benches/scale_growth.png`` and writes the scale
section of ``benches/RESULTS.md``.

    cargo bench -p aloa-core --bench scale
    python benches/plot_scale.py            # --criterion DIR if CARGO_TARGET_DIR is unusual

Every number is criterion's median of one run; the ratios divide medians of the same run,
so the machine's load cancels out of them better than out of the absolute times.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import pathlib
import platform
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benches" / "RESULTS.md"
PNG = ROOT / "benches" / "scale_growth.png"
BEGIN, END = "<!-- scale:begin -->", "<!-- scale:end -->"
OBSTACLES = (1, 10, 100, 1_000, 10_000)
CLOUDS = (1_000, 10_000, 100_000)


def criterion_dir() -> pathlib.Path:
    target = os.environ.get("CARGO_TARGET_DIR")
    return pathlib.Path(target) / "criterion" if target else ROOT / "target" / "criterion"


def median_ns(base: pathlib.Path, group: str, name: str) -> float:
    """Criterion's median estimate (ns) of ``group/name`` (ids are stored with ``_``)."""
    path = base / group / name.replace("/", "_") / "new" / "estimates.json"
    return float(json.loads(path.read_text())["median"]["point_estimate"])


def commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
    except OSError:
        return "?"


def fmt(ns: float) -> str:
    us = ns / 1e3
    if us >= 1000:
        return f"{us / 1e3:.2f} ms"
    return f"{us:.2f} µs" if us < 100 else f"{us:.0f} µs"


def plot(step: dict, cloud: dict, update: dict, png: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    window = step[1]
    a.plot(OBSTACLES, [step[n] / 1e3 for n in OBSTACLES], "o-", label="window + N-1 spheres")
    a.plot(CLOUDS, [cloud[n] / 1e3 for n in CLOUDS], "s-", label="window as an N-point cloud")
    a.axhline(window / 1e3, color="grey", ls="--", lw=1, label="the paper's window step")
    a.axhline(3 * window / 1e3, color="tab:red", ls=":", lw=1, label="3 x the window step")
    a.set_xscale("log")
    a.set_ylim(0, max(max(step.values()), max(cloud.values())) / 1e3 * 1.15)
    a.set_xlabel("obstacles / cloud points N")
    a.set_ylabel("step (µs, median)")
    a.set_title("(a) a control step along fig3, against the scene's size")
    a.legend(fontsize=8, loc="upper left")
    for key, style, label in (
        ("set_points", "o-", "aloa: new frame (tree rebuilt)"),
        ("parry_bvh_build", "o--", "parry Bvh::from_leaves"),
        ("nearest", "s-", "aloa: nearest point to a link"),
        ("parry_nearest", "s--", "parry Bvh::find_best"),
    ):
        b.plot(CLOUDS, [update[key][n] / 1e3 for n in CLOUDS], style, label=label)
    b.set_xscale("log")
    b.set_yscale("log")
    b.set_xlabel("cloud points N")
    b.set_ylabel("µs (median)")
    b.set_title("(b) a point cloud's tree: building it, querying it")
    b.legend(fontsize=8)
    fig.savefig(png, dpi=110)


def section(step: dict, cloud: dict, update: dict, load: str) -> str:
    window = step[1]
    L = [
        BEGIN,
        "## Scale: many obstacles and point clouds",
        "",
        "Written by `python benches/plot_scale.py` from `cargo bench -p aloa-core --bench "
        f"scale` (criterion medians, each group's last run; commit {commit()}, "
        f"{dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()}, "
        f"load average at the end {load}). The machine is shared: absolute times carry the "
        "load, the ratios (medians of the same run) much less.",
        "",
        "A control step along fig3 (ALOA, circle, window) at 1 ms, replayed: `obstacles/N` is "
        "the window plus N - 1 spheres of 2 cm scattered around the arm but never within "
        "`d_outer` + 3 cm of its motion (the QP is fig3's; what grows is the broad phase); "
        "`cloud/N` is the window given as N points along its edges (one pair per link and "
        "cloud, at the nearest point).",
        "",
        "| scene | N | step | / window step |",
        "|---|---:|---:|---:|",
    ]
    for n in OBSTACLES:
        what = "the paper's window" if n == 1 else "window + spheres"
        L.append(f"| {what} | {n:,} | {fmt(step[n])} | {step[n] / window:.2f}x |")
    for n in CLOUDS:
        L.append(
            f"| window as a point cloud | {n:,} | {fmt(cloud[n])} | {cloud[n] / window:.2f}x |"
        )
    L += [
        "",
        "Target: a 10 000-point cloud within 3x the window step: "
        f"**{cloud[10_000] / window:.2f}x**.",
        "",
        "A point cloud's own tree (a camera frame of N points: half on the window's edges, half "
        "on a wall behind it), against parry's `Bvh` on the same points with the same bound:",
        "",
        "| N | new frame (aloa) | parry `Bvh::from_leaves` | nearest point (aloa) | parry "
        "`find_best` |",
        "|---:|---:|---:|---:|---:|",
    ]
    for n in CLOUDS:
        u = {k: update[k][n] for k in update}
        L.append(
            f"| {n:,} | {fmt(u['set_points'])} | {fmt(u['parry_bvh_build'])} | "
            f"{fmt(u['nearest'])} | {fmt(u['parry_nearest'])} |"
        )
    L += ["", "![growth](scale_growth.png)", "", END]
    return "\n".join(L)


def write_section(text: str, results: pathlib.Path) -> None:
    old = results.read_text() if results.exists() else ""
    if BEGIN in old and END in old:
        new = old[: old.index(BEGIN)] + text + old[old.index(END) + len(END) :]
    else:
        new = old.rstrip("\n") + "\n\n" + text + "\n"
    results.write_text(new)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--criterion", type=pathlib.Path, default=criterion_dir())
    ap.add_argument("--results", type=pathlib.Path, default=RESULTS)
    ap.add_argument("--png", type=pathlib.Path, default=PNG)
    a = ap.parse_args(argv)
    base = a.criterion
    step = {n: median_ns(base, "scale_step", f"obstacles/{n}") for n in OBSTACLES}
    cloud = {n: median_ns(base, "scale_step", f"cloud/{n}") for n in CLOUDS}
    update = {
        key: {n: median_ns(base, "scale_cloud", f"{key}/{n}") for n in CLOUDS}
        for key in ("set_points", "parry_bvh_build", "nearest", "parry_nearest")
    }
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    plot(step, cloud, update, a.png)
    write_section(section(step, cloud, update, load), a.results)
    print(f"wrote {a.png} and the scale section of {a.results}")
    print(f"10 000-point cloud: {cloud[10_000] / step[1]:.2f}x the window step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
