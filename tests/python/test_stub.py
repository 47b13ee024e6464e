"""The stub's settings follow from the core's settings table, and the binding reads it.

The block of ``_aloa.pyi`` between the two ``generated`` comments is made from
``aloa.SETTINGS`` by :func:`settings_block`; after changing the table, rewrite it with
``python tests/python/test_stub.py --write``.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import aloa

# The stub in the source tree: the one committed (and installed by `pip install .`).
STUB = pathlib.Path(__file__).resolve().parents[2] / "crates/aloa-py/python/aloa/_aloa.pyi"
BEGIN = "# --- generated from aloa.SETTINGS (python tests/python/test_stub.py --write) ---\n"
END = "# --- end of the generated block ---\n"
TYPES = {"float": "float", "int": "int", "bool": "bool"}


def literal(names: list[str]) -> str:
    return "Literal[" + ", ".join(f'"{n}"' for n in names) + "]"


def shown(value: object) -> str:
    """A default as the stub's comments show it: 1.75, 25, 1e-9, 1e6, True, "relax"."""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        text = format(value, "g")
        mantissa, _, exponent = text.partition("e")
        return f"{mantissa}e{int(exponent)}" if exponent else text
    return str(value)


# Settings that `simulate` and `Scenario.simulate` take as their own parameters (the run's
# dt sets the controller's), so their `**settings` must not repeat them.
RUN_PARAMETERS = ("dt",)


def settings_block(table: list[dict]) -> str:
    by_name = {s["name"]: s for s in table}
    keywords = [s for s in table if s["keyword"]]

    def entry(s: dict) -> str:
        kind = literal(s["choices"]) if s["type"] == "choice" else TYPES[s["type"]]
        return f"    {s['name']}: {kind}  # {s['doc']} ({shown(s['default'])})\n"

    lines = [
        BEGIN,
        f"SchemeName = {literal(by_name['scheme']['choices'])}\n",
        f"SolverName = {literal(by_name['solver']['choices'])}\n",
        "\n",
        "class RunSettings(TypedDict, total=False):\n",
        '    """Keyword settings of ``simulate`` and ``Scenario.simulate``."""\n',
        "\n",
    ]
    lines += [entry(s) for s in keywords if s["name"] not in RUN_PARAMETERS]
    lines += [
        "\n",
        "class Settings(RunSettings, total=False):\n",
        '    """Keyword settings of ``Controller``: a run\'s, and its own control period."""\n',
        "\n",
    ]
    lines += [entry(s) for s in keywords if s["name"] in RUN_PARAMETERS]
    lines.append(END)
    return "".join(lines)


def stub_block(text: str) -> str:
    start, end = text.index(BEGIN), text.index(END) + len(END)
    return text[start:end]


def test_stub_settings_follow_from_the_core_table():
    assert stub_block(STUB.read_text()) == settings_block(aloa.SETTINGS)


def test_the_binding_reads_the_table():
    table = aloa.SETTINGS
    assert [s["name"] for s in table if s["keyword"]] == aloa.SETTING_NAMES
    ctrl = aloa.Controller(aloa.Robot.pa10(), aloa.Scene.paper("window"))
    assert list(ctrl.settings) == [s["name"] for s in table]
    assert ctrl.settings == {s["name"]: s["default"] for s in table}
    # Every keyword is taken, by the value type the table gives it.
    other = {"float": 0.07, "int": 77, "bool": False}
    for s in table:
        if not s["keyword"]:
            continue
        value = s["choices"][-1] if s["type"] == "choice" else other[s["type"]]
        if s["name"] == "d_inner":
            value = 0.01
        got = aloa.Controller(aloa.Robot.pa10(), aloa.Scene(), **{s["name"]: value}).settings
        assert got[s["name"]] == value, s["name"]
    with pytest.raises(TypeError, match="alpha, beta"):
        aloa.Controller(aloa.Robot.pa10(), aloa.Scene(), gamma=1.0)


def test_solve_qp_reads_tol_max_iter_polish_through_the_same_table():
    q, p = np.eye(2), np.array([1.0, -2.0])
    capped = aloa.solve_qp(q, p, A=np.ones((1, 2)), b=[-10.0], max_iter=1, polish=False)
    assert capped.status == "max_iterations" and capped.iterations == 1
    for name, bad in [("max_iter", 0), ("polish", 1), ("tol", "x")]:
        with pytest.raises(ValueError, match=name):
            aloa.solve_qp(q, p, **{name: bad})


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/python/test_stub.py --write")
    text = STUB.read_text()
    STUB.write_text(text.replace(stub_block(text), settings_block(aloa.SETTINGS)))
