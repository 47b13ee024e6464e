"""Regenerate assets/reference/fig2.csv ... fig9.csv from the Python reference and print a
summary per scenario.

    python tests/reference/generate_reference.py            # all scenarios, dt = 0.01 s
    python tests/reference/generate_reference.py fig3 fig7  # a subset
    python tests/reference/generate_reference.py --no-write # summary only
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import aloa_reference as ref

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT_DIR = ROOT / "assets" / "reference"
DT = 0.01


def intervals(t: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """[first, last] sample times of each maximal run where mask holds."""
    out, start = [], None
    for k, flag in enumerate(mask):
        if flag and start is None:
            start = k
        if start is not None and (not flag or k == len(mask) - 1):
            end = k if flag else k - 1
            out.append((float(t[start]), float(t[end])))
            start = None
    return out


def summarize(name: str, sc: ref.Scenario, traj: ref.Trajectory) -> dict:
    rows = traj.rows
    t, q, dq, ddq = rows[:, 0], rows[:, 1:9], rows[:, 9:17], rows[:, 17:25]
    dmin, err = rows[:, 25], rows[:, 26]
    k_min = int(np.argmin(dmin))
    tol = 1e-9
    return {
        "name": name,
        "scheme": sc.scheme,
        "path": sc.shape,
        "obstacle": sc.obstacle,
        "max_tip_error": float(err.max()),
        "min_d": float(dmin[k_min]),
        "t_min_d": float(t[k_min]),
        "collisions": intervals(t, dmin < ref.D_INNER),
        "final_d": float(dmin[-1]),
        "qp_failures": [s for s in traj.status if s != "Solved"],
        "failure_intervals": intervals(
            t, np.array([s != "Solved" for s in traj.status])
        ),
        "q_ok": bool(np.all((q >= ref.Q_MIN - tol) & (q <= ref.Q_MAX + tol))),
        "dq_ok": bool(np.all((dq >= ref.DQ_MIN - tol) & (dq <= ref.DQ_MAX + tol))),
        "ddq_ok": bool(np.all((ddq >= ref.DDQ_MIN - tol) & (ddq <= ref.DDQ_MAX + tol))),
        "max_abs_ddq": float(np.abs(ddq).max()),
        "max_iterations": int(max(traj.iterations)),
    }


def print_summary(s: dict) -> None:
    coll = ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in s["collisions"]) or "never"
    fails = s["qp_failures"]
    fail_txt = "none"
    if fails:
        spans = ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in s["failure_intervals"])
        fail_txt = f"{len(fails)} steps in {spans} ({', '.join(sorted(set(fails)))})"
    print(
        f"{s['name']}: {s['scheme'].upper():4s} {s['path']:9s} {s['obstacle']:6s} "
        f"max tip err {s['max_tip_error']:.3e} m | min d {s['min_d']:.4f} m at t={s['t_min_d']:.2f} | "
        f"d<{ref.D_INNER}: {coll} | final d {s['final_d']:.4f} m | QP failures {fail_txt} | "
        f"limits q/dq/ddq {'ok' if s['q_ok'] else 'VIOLATED'}/"
        f"{'ok' if s['dq_ok'] else 'VIOLATED'}/{'ok' if s['ddq_ok'] else 'VIOLATED'} "
        f"(max |ddq| {s['max_abs_ddq']:.4f}) | max QP iters {s['max_iterations']}",
        flush=True,
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", default=list(ref.SCENARIOS))
    parser.add_argument("--no-write", action="store_true", help="do not write the CSVs")
    args = parser.parse_args(argv)
    if not args.no_write:
        OUT_DIR.mkdir(parents=True, exist_ok=True)
    for name in args.scenarios:
        sc = ref.SCENARIOS[name]
        traj = ref.simulate(sc, DT)
        if not args.no_write:
            ref.write_csv(OUT_DIR / f"{name}.csv", traj.rows)
        print_summary(summarize(name, sc, traj))
    return 0


if __name__ == "__main__":
    sys.exit(main())
