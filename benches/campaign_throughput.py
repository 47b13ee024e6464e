"""Campaign throughput in one process: scenes per second run in this thread, on a pool of
threads (``workers``) and on a local Ray (``ray.init(num_cpus=...)``), the same campaign
each time (their records are checked equal). Prints a Markdown table with the machine's
load average before and after.

    python3 benches/campaign_throughput.py --scenes 240 --workers 2
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import aloa


def _strip(runs: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in runs]


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--scenes", type=int, default=240)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--no-ray", action="store_true")
    args = p.parse_args()
    robot = aloa.Robot.pa10()
    kw = dict(scenes=args.scenes, seed=0, schemes=("cbf", "aloa", "man"), progress=False)
    load0 = os.getloadavg()
    modes: dict[str, dict] = {
        "this thread": {},
        f"{args.workers} threads": dict(workers=args.workers),
    }
    if not args.no_ray:
        import ray

        ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
        modes[f"local Ray, {args.workers} CPUs"] = dict(ray="local")
    times: dict[str, list[float]] = {m: [] for m in modes}
    reference = None
    batch = None
    # Interleaved repeats: the machine's load drifts alike for every mode.
    for _ in range(args.repeats):
        for mode, extra in modes.items():
            t0 = time.perf_counter()
            r = aloa.campaign(robot, **kw, **extra)
            times[mode].append(time.perf_counter() - t0)
            if reference is None:
                reference = _strip(r["runs"])
            assert _strip(r["runs"]) == reference, mode
            batch = r.get("ray", {}).get("batch", batch)
    load1 = os.getloadavg()
    serial = statistics.median(times["this thread"])
    print(
        f"{args.scenes} scenes x 3 schemes (PA10, dt 10 ms), median of {args.repeats}; "
        f"load average {load0[0]:.1f} before, {load1[0]:.1f} after; Ray batch {batch}\n"
    )
    print("| mode | time (s) | scenes/s | speed-up |")
    print("|---|---|---|---|")
    for mode in modes:
        t = statistics.median(times[mode])
        print(f"| {mode} | {t:.2f} | {args.scenes / t:.0f} | {serial / t:.2f}x |")


if __name__ == "__main__":
    main()
