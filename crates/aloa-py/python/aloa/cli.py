"""The ``aloa`` command line.

``aloa reproduce``
    Simulates the paper's eight scenarios (SPEC §7, fig2...fig9), writes one PNG figure each
    and ``summary.md`` / ``summary.json`` comparing with the paper, prints the table, and
    exits non-zero if a run fails: it raised, an ALOA run collided or broke a limit, or the
    MAN baseline of fig2 / fig6 did not collide.

``aloa simulate``
    One run of a chosen robot, obstacle, path and scheme: PNG, CSV of the trajectory and
    ``summary.json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

from . import AloaError, Robot, Scene, Trajectory, __version__, paths, scenarios, simulate

# Scenarios whose MAN baseline must collide (the paper's point). fig4's smaller tricuspid
# only grazes the window (SPEC §7), so it is reported but not required to collide.
MAN_MUST_COLLIDE = ("fig2", "fig6")


def _finite(x: Any) -> Any:
    """JSON has no inf/NaN: they become null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


def _progress(label: str, stream: Any) -> Any:
    tty = stream.isatty()

    def report(done: int, total: int) -> None:
        if tty:
            stream.write(f"\r  {label}: {100 * done // max(total, 1):3d}%")
            stream.flush()

    return report


def _plot(traj: Trajectory, png: str, title: str) -> str | None:
    """Draws the figure; returns a note instead of failing when matplotlib is missing."""
    try:
        from . import plot

        plot.trajectory(traj, png, title=title)
        return None
    except ImportError as e:
        return f"figure skipped: {e}"


def write_csv(traj: Trajectory, path: str) -> None:
    """One row per step: t, q*, dq*, ddq*, tip, reference, error, min_distance, solver data."""
    n = traj.dof
    cols = (
        ["t"]
        + [f"q{i + 1}" for i in range(n)]
        + [f"dq{i + 1}" for i in range(n)]
        + [f"ddq{i + 1}" for i in range(n)]
        + ["tip_x", "tip_y", "tip_z", "ref_x", "ref_y", "ref_z", "error", "min_distance"]
        + ["status", "iterations", "residual", "active_pairs"]
    )
    t, q, dq, ddq = traj.t, traj.q, traj.dq, traj.ddq
    tip, ref, err, dist = traj.tip, traj.reference, traj.error, traj.min_distance
    status, iters, res, active = traj.status, traj.iterations, traj.residual, traj.active_pairs
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for k in range(len(t)):
            w.writerow(
                [repr(float(t[k]))]
                + [repr(float(v)) for v in (*q[k], *dq[k], *ddq[k], *tip[k], *ref[k])]
                + [repr(float(err[k])), repr(float(dist[k]))]
                + [status[k], int(iters[k]), repr(float(res[k])), int(active[k])]
            )


def _interval_str(intervals: Sequence[Sequence[float]] | None) -> str:
    if not intervals:
        return "never"
    return ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in intervals)


def _expectations(name: str, scheme: str, summary: dict[str, Any]) -> list[str]:
    """The expectations a scenario's run missed (empty: as the paper says)."""
    failed = []
    if scheme == "aloa":
        if summary["collision_intervals"]:
            when = _interval_str(summary["collision_intervals"])
            failed.append(f"ALOA collided (d_m < d_inner during {when} s)")
        if not summary["limits_respected"]:
            parts = [
                f"{k[:-11]} x{summary[k]['count']} (worst +{summary[k]['worst_excess']:.3g})"
                for k in ("q_violations", "dq_violations", "ddq_violations")
                if summary[k]["count"]
            ]
            failed.append("ALOA broke joint limits: " + ", ".join(parts))
    elif name in MAN_MUST_COLLIDE and not summary["collision_intervals"]:
        failed.append("the MAN baseline did not collide")
    return failed


def _warnings(summary: dict[str, Any]) -> list[str]:
    """What a run did that the paper does not show but that is no failed expectation."""
    counts = summary["status_counts"]
    relaxed = counts.get("relaxed", 0)
    braked = summary["failed_steps"] - relaxed
    notes = []
    if braked:
        notes.append(f"{braked} steps unsolved, braking")
    if relaxed:
        notes.append(f"{relaxed} steps relaxed")
    return notes


def _row(rec: dict[str, Any]) -> list[str]:
    """One line of the table, in the order of HEADER."""
    paper_err = rec["paper_max_error"]
    pc = rec["paper_collision"]
    cells = [
        rec["name"],
        rec["scheme"].upper(),
        rec["path"],
        rec["obstacle"],
        f"{paper_err:.3e}" if paper_err is not None else "~1e-4 order",
    ]
    s = rec.get("summary")
    if s is None:
        paper_coll = f"[{pc[0]:.2f}, {pc[1]:.2f}]" if pc else "never"
        cells += ["—", paper_coll, "—", "—", "—", "—", "—", "—", "—"]
    else:
        relaxed = s["status_counts"].get("relaxed", 0)
        cells += [
            f"{s['max_error']:.3e}",
            f"[{pc[0]:.2f}, {pc[1]:.2f}]" if pc else "never",
            _interval_str(s["collision_intervals"]),
            f"{s['min_distance']:.4f}",
            f"{s['final_distance']:.4f}",
            "yes" if s["limits_respected"] else "NO",
            f"{s['failed_steps'] - relaxed}/{relaxed}",
            f"{s['iterations_median']}/{s['iterations_p99']}/{s['iterations_max']}",
            f"{s['wall_time_s']:.2f}",
        ]
    check = "ok" if rec["ok"] else "FAIL: " + "; ".join(rec["failed"])
    if rec.get("warnings"):
        check += " (" + "; ".join(rec["warnings"]) + ")"
    cells.append(check)
    return cells


HEADER = [
    "fig",
    "scheme",
    "path",
    "obstacle",
    "paper max err (m)",
    "our max err (m)",
    "paper d<0.05 (s)",
    "our d<0.05 (s)",
    "min d (m)",
    "final d (m)",
    "limits ok",
    "failed/relaxed",
    "iters med/p99/max",
    "wall (s)",
    "check",
]


def _markdown(records: list[dict[str, Any]], dt: float) -> str:
    lines = [
        "# aloa reproduce: the paper's scenarios (SPEC §7)",
        "",
        f"dt = {dt:g} s; PA10 with tool; default settings of SPEC §1. "
        "'failed/relaxed': steps whose QP was not solved and the arm braked / steps solved "
        "by the relaxed QP (tracking as close as the constraints allow).",
        "",
        "| " + " | ".join(HEADER) + " |",
        "|" + "---|" * len(HEADER),
    ]
    lines += ["| " + " | ".join(_row(r)) + " |" for r in records]
    errors = [r for r in records if r.get("error")]
    if errors:
        lines += ["", "## Errors", ""] + [f"- {r['name']}: {r['error']}" for r in errors]
    notes = [r for r in records if r.get("note")]
    if notes:
        lines += ["", "## Notes", ""] + [f"- {r['name']}: {r['note']}" for r in notes]
    return "\n".join(lines) + "\n"


def _write_summaries(out: str, records: list[dict[str, Any]], dt: float) -> None:
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(_finite({"dt": dt, "scenarios": records}), f, indent=2)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(_markdown(records, dt))


def reproduce(out: str, dt: float, names: Sequence[str] | None = None) -> int:
    os.makedirs(out, exist_ok=True)
    chosen = [s for s in scenarios() if not names or s.name in names]
    unknown = sorted(set(names or ()) - {s.name for s in chosen})
    if unknown:
        print(f"aloa reproduce: unknown scenario(s) {', '.join(unknown)}", file=sys.stderr)
        return 2
    records: list[dict[str, Any]] = []
    for i, sc in enumerate(chosen, 1):
        label = f"[{i}/{len(chosen)}] {sc.name} {sc.scheme.upper()} {sc.path}/{sc.obstacle}"
        rec: dict[str, Any] = {
            "name": sc.name,
            "scheme": sc.scheme,
            "path": sc.path,
            "obstacle": sc.obstacle,
            "paper_max_error": sc.paper_max_error,
            "paper_collision": sc.paper_collision,
            "summary": None,
            "figure": None,
            "error": None,
            "ok": False,
            "failed": [],
            "warnings": [],
        }
        start = time.perf_counter()
        try:
            traj = sc.simulate(dt=dt, progress=_progress(label, sys.stderr))
            summary = traj.summary()
            rec["summary"] = summary
            rec["failed"] = _expectations(sc.name, sc.scheme, summary)
            rec["warnings"] = _warnings(summary)
            png = os.path.join(out, f"{sc.name}.png")
            title = f"{sc.name}: {sc.scheme.upper()}, {sc.path}, {sc.obstacle} obstacle"
            note = _plot(traj, png, title)
            if note:
                rec["note"] = note
            else:
                rec["figure"] = os.path.basename(png)
        except Exception as e:  # keep going: one broken run must not lose the others
            rec["error"] = f"{type(e).__name__}: {e}"
            rec["failed"] = [f"the run raised {type(e).__name__}"]
        rec["ok"] = not rec["failed"]
        records.append(rec)
        _write_summaries(out, records, dt)
        verdict = "ok" if rec["ok"] else "FAIL (" + "; ".join(rec["failed"]) + ")"
        if sys.stderr.isatty():
            sys.stderr.write("\r")
        print(f"  {label}: {verdict} [{time.perf_counter() - start:.1f} s]", file=sys.stderr)
    print(_markdown(records, dt))
    print(f"wrote {os.path.join(out, 'summary.md')}, summary.json and the figures to {out}")
    failed = [r["name"] for r in records if not r["ok"]]
    if failed:
        print(f"aloa reproduce: {len(failed)} run(s) failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


def simulate_command(args: argparse.Namespace) -> int:
    if args.robot == "pa10":
        robot = Robot.pa10()
    elif args.robot == "panda":
        robot = Robot.panda()
    else:
        robot = Robot.from_urdf(args.robot, args.base_link, args.tip_link)
    scene = Scene.paper(args.obstacle)
    traj = simulate(
        robot,
        scene,
        path=paths.named(args.path),
        scheme=args.scheme,
        duration=args.duration,
        dt=args.dt,
        solver=args.solver,
        progress=_progress(f"{args.scheme} {args.path}/{args.obstacle}", sys.stderr),
    )
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    os.makedirs(args.out, exist_ok=True)
    stem = f"{args.scheme}_{args.path}_{args.obstacle}"
    summary = traj.summary()
    write_csv(traj, os.path.join(args.out, f"{stem}.csv"))
    record = {
        "robot": robot.name,
        "obstacle": args.obstacle,
        "path": args.path,
        "scheme": args.scheme,
        "dt": args.dt,
        "settings": traj.settings,
        "summary": summary,
    }
    note = _plot(traj, os.path.join(args.out, f"{stem}.png"), f"{robot.name}: {stem}")
    if note:
        record["note"] = note
        print(note, file=sys.stderr)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(_finite(record), f, indent=2)
    print(
        f"max error {summary['max_error']:.3e} m, min distance {summary['min_distance']:.4f} m, "
        f"collisions {_interval_str(summary['collision_intervals'])}, "
        f"limits {'respected' if summary['limits_respected'] else 'VIOLATED'}, "
        f"{summary['failed_steps']} unsolved steps; wrote {args.out}/{stem}.png, .csv, summary.json"
    )
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="aloa", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"aloa {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("reproduce", help="simulate the paper's eight scenarios and compare")
    r.add_argument("--out", default="out", help="output directory (default: out/)")
    r.add_argument("--dt", type=float, default=0.01, help="control period in s (default 0.01)")
    r.add_argument("--only", nargs="+", metavar="FIG", help="run only these scenarios (fig2 ...)")

    s = sub.add_parser("simulate", help="one run: PNG, CSV and summary.json")
    s.add_argument("--robot", default="pa10", help="pa10, panda or a URDF file")
    s.add_argument("--base-link", default=None, help="URDF base link (default: the root)")
    s.add_argument("--tip-link", default=None, help="URDF tip link (default: the deepest leaf)")
    s.add_argument("--obstacle", choices=("window", "point"), default="window")
    s.add_argument("--path", choices=paths.NAMES, default="circle")
    s.add_argument("--scheme", choices=("aloa", "man"), default="aloa")
    s.add_argument("--solver", choices=("pc", "clarabel"), default="pc")
    s.add_argument("--dt", type=float, default=0.01, help="control period in s (default 0.01)")
    s.add_argument("--duration", type=float, default=None, help="simulated time in s")
    s.add_argument("--out", default="out", help="output directory (default: out/)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "reproduce":
            return reproduce(args.out, args.dt, args.only)
        return simulate_command(args)
    except (ValueError, OSError, AloaError) as e:
        print(f"aloa {args.command}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
