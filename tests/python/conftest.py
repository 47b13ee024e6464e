"""Shared fixtures of the Python tests: robots, scenes and the repository's assets."""

from __future__ import annotations

import pathlib
import signal
import sys

import numpy as np
import pytest

import aloa

ASSETS = pathlib.Path(__file__).resolve().parents[2] / "assets"

# A shell without job control starts a background command with SIGINT ignored (POSIX), and
# Python then installs no KeyboardInterrupt handler, so the Ctrl-C tests would hear nothing:
# give the session (and, through exec, the commands it starts) Python's own handler.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def example_robot_data() -> pathlib.Path:
    """The `robots/` folder of the example-robot-data package (a test dependency)."""
    for entry in sys.path:
        robots = pathlib.Path(entry) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if robots.is_dir():
            return robots
    raise RuntimeError(
        "example-robot-data is not installed: pip install example-robot-data "
        "(it is in the [test] extra)"
    )


# SPEC §3 test vectors.
DQ_SPEC = np.array([0.1, -0.2, 0.3, 0.1, -0.1, 0.2, 0.3, -0.2])
Q_SPEC = np.array([0.3, -0.5, 0.7, 1.2, -0.4, 0.9, -1.1, 0.6])


@pytest.fixture(scope="session")
def pa10() -> aloa.Robot:
    return aloa.Robot.pa10()


@pytest.fixture(scope="session")
def panda() -> aloa.Robot:
    return aloa.Robot.panda()


@pytest.fixture(scope="session")
def window() -> aloa.Scene:
    return aloa.Scene.paper("window")


@pytest.fixture(scope="session")
def point_scene() -> aloa.Scene:
    return aloa.Scene.paper("point")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20190)
