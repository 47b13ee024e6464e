"""The command line's arguments: every number checked where it is read, every name in
any case (as the Python API takes them), the robot options by the Python API's names."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from typing import Any

from .. import __version__, paths


def _number(kind: type, low: float | None = None, high: float | None = None, open_low=False):
    """An argparse type: a finite ``kind`` within [low, high] (``open_low``: > low)."""

    def parse(text: str) -> Any:
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'an integer' if kind is int else 'a number'}"
            ) from None
        if kind is float and not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text!r} is not finite")
        if low is not None and (v <= low if open_low else v < low):
            raise argparse.ArgumentTypeError(f"{text} must be {'>' if open_low else '>='} {low:g}")
        if high is not None and v > high:
            raise argparse.ArgumentTypeError(f"{text} must be <= {high:g}")
        return v

    parse.__name__ = "positive number" if open_low else kind.__name__
    return parse


POSITIVE = _number(float, 0.0, open_low=True)
POSITIVE_INT = _number(int, 1)
COUNT = _number(int, 0)


def _numbers(text: str) -> list[float]:
    """``3`` or ``0.1,-0.2,0.3``: finite numbers, comma-separated."""
    values = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{part!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{part!r} is not finite")
        values.append(v)
    return values


def _positive_numbers(text: str) -> list[float]:
    values = _numbers(text)
    if any(v <= 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text}: limits must be > 0")
    return values


def _word(names: Sequence[str]):
    """An argparse type: one of ``names``, in any case (as the Python API takes them)."""

    def parse(text: str) -> str:
        word = text.strip().lower()
        if word not in names:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not one of {', '.join(names)} (any case)"
            )
        return word

    parse.__name__ = "name"
    return parse


def _words(names: Sequence[str]):
    """An argparse type: a comma-separated list of ``names`` (any case), none repeated."""
    one = _word(names)

    def parse(text: str) -> list[str]:
        words = [one(w) for w in text.split(",") if w.strip()]
        if not words:
            raise argparse.ArgumentTypeError("expected at least one name")
        if len(set(words)) != len(words):
            raise argparse.ArgumentTypeError(f"{text!r} names one twice")
        return words

    parse.__name__ = "names"
    return parse


SCHEMES = ("cbf", "aloa", "man")
# What a URDF mesh becomes, as Robot.from_urdf(mesh=...) takes it.
MESH_SHAPES = ("pieces", "hull", "capsule")
DESCRIPTION = (
    "aloa keeps a redundant robot arm away from obstacles (and from itself) while its tip "
    "follows a path, choosing joint accelerations every control tick. The commands "
    "reproduce the paper's scenarios, run one simulation, run a randomised campaign, plan "
    "and reach a goal, and view a run in 3D."
)


def _robot_arguments(p: argparse.ArgumentParser, mujoco: bool = False) -> None:
    """The robot options of simulate and campaign (the Python API's, by the same names)."""
    g = p.add_argument_group("robot (as Robot.from_urdf and Robot.with_* take it)")
    g.add_argument("--base-link", default=None, help="URDF base link (default: the root)")
    g.add_argument(
        "--tip-link",
        default=None,
        help="URDF tip link (default: the arm's flange, chosen by aloa's URDF rule; "
        "two arms or several candidates are refused, listing them)",
    )
    g.add_argument(
        "--collision",
        type=_word(("urdf", "segments")),
        default=None,
        help="link shapes of a URDF robot: its collision geometry (urdf) or centre-lines "
        "(segments); default: as Robot.from_urdf",
    )
    g.add_argument(
        "--mesh",
        type=_word(MESH_SHAPES),
        default=None,
        help="what a URDF mesh becomes: convex pieces within --mesh-bound of it (pieces, "
        "the default, as Robot.from_urdf), one convex hull (hull) or a fitted capsule (capsule)",
    )
    g.add_argument(
        "--mesh-bound",
        type=_number(float, 0.0, 1.0, open_low=True),
        default=None,
        metavar="M",
        help="--mesh pieces: how far a piece may lie outside its mesh, m (default 0.003)",
    )
    g.add_argument(
        "--max-pieces",
        type=_number(int, 1, 256),
        default=None,
        metavar="N",
        help="--mesh pieces: at most this many pieces per mesh (default 8)",
    )
    g.add_argument(
        "--package-dir",
        action="append",
        metavar="DIR",
        help="a folder searched for package://NAME/... meshes (repeatable)",
    )
    g.add_argument(
        "--allow-outside-package",
        action="store_true",
        help="read mesh files outside their package and the URDF's model root (only for a "
        "URDF you trust; see docs/guide/security.md)",
    )
    g.add_argument(
        "--dq-max",
        type=_positive_numbers,
        metavar="V[,V...]",
        help="joint speed limits (rad/s or m/s): one for every joint, or one per joint",
    )
    g.add_argument(
        "--ddq-max",
        type=_positive_numbers,
        metavar="A[,A...]",
        help="joint acceleration limits (rad/s², m/s²): one for every joint, or one per "
        "joint; a URDF without acceleration limits needs it for cbf",
    )
    g.add_argument(
        "--home",
        type=_numbers,
        metavar="Q1,Q2,...",
        help="the start configuration, one value per joint (default: the robot's home)",
    )


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="aloa", description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"aloa {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    r = sub.add_parser(
        "reproduce",
        help="simulate the paper's eight scenarios and compare with it",
        description="Simulates the paper's eight scenarios (fig2 ... fig9), writes a figure "
        "each and summary.md / summary.json comparing with the paper; exits 1 if a run "
        "misses what the paper shows.",
    )
    r.add_argument("--out", default="out", help="output folder (default: out/)")
    r.add_argument("--dt", type=POSITIVE, default=0.01, help="control period in s (0.01)")
    r.add_argument(
        "--only",
        nargs="+",
        metavar="FIG",
        type=str.lower,
        help="run only these scenarios (fig2 ... fig9)",
    )
    r.add_argument(
        "--animate",
        nargs="?",
        const="mp4",
        type=_word(("mp4", "gif")),
        default=None,
        help="also write an animation per figure (mp4 with ffmpeg, the default; or gif)",
    )
    r.add_argument("--fps", type=POSITIVE, default=20.0, help="animation frames per second (20)")

    s = sub.add_parser(
        "simulate",
        help="one run: PNG, CSV and summary.json",
        description="One run of a robot along a path among obstacles (the paper's window or "
        "point, or a scene file), under a scheme: the CSV of every step, a figure and "
        "summary.json in --out.",
    )
    s.add_argument("--robot", default="pa10", help="pa10 (default), panda or a URDF file")
    _robot_arguments(s)
    obstacles = s.add_mutually_exclusive_group()
    obstacles.add_argument(
        "--obstacle", type=_word(("window", "point")), default="window", help="the paper's scene"
    )
    obstacles.add_argument(
        "--scene",
        metavar="FILE",
        default=None,
        help="obstacles from a scene file: aloa's .json / .yaml, or MoveIt's .scene",
    )
    s.add_argument("--path", type=_word(paths.NAMES), default="circle", help="the paper's path")
    s.add_argument(
        "--scheme",
        type=_word(SCHEMES),
        default="cbf",
        help=(
            "cbf (the default: SPEC §8, docs/spec.md), the paper's scheme (aloa), "
            "or its baseline (man); any case"
        ),
    )
    s.add_argument("--solver", type=_word(("pc", "clarabel")), default="pc")
    s.add_argument("--dt", type=POSITIVE, default=0.01, help="control period in s (0.01)")
    s.add_argument("--duration", type=POSITIVE, default=None, help="simulated time in s")
    s.add_argument("--out", default="out", help="output folder (default: out/)")

    c = sub.add_parser(
        "campaign",
        help="random scenes, schemes side by side: the table",
        description="Randomised scenes near a robot's free motion, several schemes side by "
        "side: the table, campaign.md / campaign.json (and campaign.parquet with pyarrow).",
    )
    c.add_argument(
        "--robot",
        default=None,
        help="pa10 (default), panda or a URDF file; with --physics mujoco: panda (default), "
        "ur5e or iiwa14",
    )
    _robot_arguments(c)
    c.add_argument("--scenes", type=POSITIVE_INT, default=500, help="number of scenes (500)")
    c.add_argument("--seed", type=COUNT, default=0, help="seed of the scenes (0)")
    c.add_argument(
        "--schemes",
        type=_words(SCHEMES),
        default=list(SCHEMES),
        help="comma-separated (cbf,aloa,man)",
    )
    c.add_argument(
        "--paths",
        type=_words(paths.NAMES),
        default=list(paths.NAMES),
        help="comma-separated paper paths (circle,tricuspid,rhodonea)",
    )
    c.add_argument(
        "--dt", type=POSITIVE, default=None, help="control period in s (0.01; 0.001 with --physics)"
    )
    c.add_argument("--duration", type=POSITIVE, default=None, help="simulated time per run in s")
    c.add_argument(
        "--workers",
        type=_number(int, 0, 1024),
        default=1,
        help="threads running scenes (0: one per core; 1)",
    )
    c.add_argument(
        "--ray", metavar="ADDRESS", default=None, help="run on a Ray cluster (auto, local, ...)"
    )
    c.add_argument("--batch", type=POSITIVE_INT, default=None, help="scenes per Ray task (auto)")
    c.add_argument(
        "--plot", action="store_true", help="draw campaign.png: minimum distances per scheme"
    )
    c.add_argument(
        "--physics",
        type=_word(("mujoco",)),
        default=None,
        help="judge the scenes with MuJoCo: the arm's meshes and its physics (aloa[mujoco])",
    )
    c.add_argument("--out", default="out", help="output folder (default: out/)")

    rc = sub.add_parser(
        "reach",
        help="plan to a goal, follow the plan under cbf, replan: summary.json",
        description="Plans a way to a goal among a scene file's obstacles (OMPL), follows "
        "it under cbf and replans when blocked (aloa.reach); writes reach.csv and "
        "summary.json into --out; exits 0 only if the goal was reached (1 otherwise).",
    )
    rc.add_argument("--robot", default="panda", help="pa10, panda (default) or a URDF file")
    _robot_arguments(rc)
    rc.add_argument(
        "--scene",
        metavar="FILE",
        default=None,
        help="obstacles from a scene file: aloa's .json / .yaml, or MoveIt's .scene",
    )
    goals = rc.add_mutually_exclusive_group(required=True)
    goals.add_argument(
        "--goal",
        nargs=3,
        type=_number(float),
        metavar=("X", "Y", "Z"),
        help="the tip's goal position (m, world frame); with --rpy or --quat a pose",
    )
    goals.add_argument(
        "--joint-goal", type=_numbers, metavar="Q1,Q2,...", help="a goal configuration"
    )
    turn = rc.add_mutually_exclusive_group()
    turn.add_argument(
        "--rpy",
        nargs=3,
        type=_number(float),
        metavar=("R", "P", "Y"),
        help="the goal's orientation: roll, pitch, yaw (rad; fixed axes x, y, z)",
    )
    turn.add_argument(
        "--quat",
        nargs=4,
        type=_number(float),
        metavar=("X", "Y", "Z", "W"),
        help="the goal's orientation as a quaternion (normalised)",
    )
    rc.add_argument(
        "--position-tolerance", type=POSITIVE, default=1e-3, help="m (0.001)"
    )
    rc.add_argument("--angle-tolerance", type=POSITIVE, default=1e-2, help="rad (0.01)")
    rc.add_argument(
        "--joint-tolerance", type=POSITIVE, default=1e-3, help="rad, for --joint-goal (0.001)"
    )
    rc.add_argument(
        "--planner",
        default="RRTConnect",
        help="an OMPL geometric planner (RRTConnect), or none: the reactive goal run",
    )
    rc.add_argument(
        "--retry-planner",
        default="BKPIECE1",
        help="every second search after a failed one (BKPIECE1), or none: --planner throughout",
    )
    rc.add_argument("--plan-time", type=POSITIVE, default=1.0, help="s per plan (1.0)")
    rc.add_argument("--max-replans", type=COUNT, default=5, help="(5)")
    rc.add_argument("--seed", type=COUNT, default=None, help="the planner's seed")
    rc.add_argument("--dt", type=POSITIVE, default=0.001, help="control period in s (0.001)")
    rc.add_argument("--timeout", type=POSITIVE, default=30.0, help="simulated s (30)")
    rc.add_argument(
        "--d-inner", type=POSITIVE, default=None, help="the barrier's distance, m (0.05)"
    )
    rc.add_argument("--out", default="out", help="output folder (default: out/)")

    v = sub.add_parser(
        "view",
        help="the interactive 3D viewer on a scenario or a saved run",
        description="Serves the 3D viewer (aloa[view]) on a scenario or a folder written by "
        "aloa simulate; --export FILE.html writes a page that opens without Python.",
    )
    v.add_argument("run", help="a scenario (fig2 ... fig9) or a folder written by aloa simulate")
    v.add_argument("--dt", type=POSITIVE, default=0.01, help="control period of a scenario in s")
    v.add_argument("--host", default="127.0.0.1", help="address to serve on (127.0.0.1)")
    v.add_argument(
        "--port", type=_number(int, 0, 65535), default=8080, help="first port tried (8080)"
    )
    v.add_argument("--open", action="store_true", help="open the page in a browser")
    v.add_argument("--export", metavar="FILE.html", help="write a self-contained HTML file, exit")
    v.add_argument("--fps", type=POSITIVE, default=25.0, help="frames per simulated second")
    return p
