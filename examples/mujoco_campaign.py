"""The safety campaign judged by MuJoCo on the Panda, the UR5e and the iiwa14.

    pip install ".[mujoco]"
    python examples/mujoco_campaign.py [--scenes 60] [--seed 0] [--schemes cbf] [--out DIR]

For each arm: the campaign's seeded scenes (``aloa.campaign``, 1-3 spheres near the free
motion along the paper's three paths, 10 s each), run kinematically at 1 kHz and replayed
on the arm's meshes, and run again on MuJoCo's physics (1 kHz control, 1 ms MuJoCo step):
the tables of :func:`aloa.mujoco.campaign`. The same as
``aloa campaign --physics mujoco --robot ARM``, for the three arms at once.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings

import aloa.mujoco


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--schemes", default="cbf", help="comma-separated (cbf,aloa,man)")
    parser.add_argument("--duration", type=float, default=None, help="s per run (the path's)")
    parser.add_argument("--out", default=None, help="also save ARM.json and ARM.md here")
    args = parser.parse_args()
    for name in aloa.mujoco.ARM_NAMES:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # which model file: the table's first line says
            arm = aloa.mujoco.load(name)
        t0 = time.perf_counter()
        result = aloa.mujoco.campaign(
            arm,
            scenes=args.scenes,
            seed=args.seed,
            schemes=args.schemes.split(","),
            duration=args.duration,
        )
        print(result["markdown"])
        print(f"({time.perf_counter() - t0:.0f} s wall)\n")
        if args.out:
            os.makedirs(args.out, exist_ok=True)
            with open(os.path.join(args.out, f"{name}.md"), "w") as f:
                f.write(result["markdown"] + "\n")
            with open(os.path.join(args.out, f"{name}.json"), "w") as f:
                json.dump(result, f, default=str)
        if result["interrupted"]:
            break


if __name__ == "__main__":
    main()
