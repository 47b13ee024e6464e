"""The package's shape: names, the type stub, lazy optional imports, the entry point."""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

import aloa
from aloa import _aloa

STUB = pathlib.Path(aloa.__file__).with_name("_aloa.pyi")


def stub_names() -> dict[str, set[str]]:
    """Top-level names of the stub, and the members of each class it declares."""
    tree = ast.parse(STUB.read_text())
    out: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[node.name] = {
                n.name for n in node.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            }
            # A subclass declared in the stub has its base's members too.
            for base in node.bases:
                if isinstance(base, ast.Name) and base.id in out:
                    out[node.name] |= out[base.id]
        elif isinstance(node, ast.FunctionDef):
            out[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = set()
    return out


def test_stub_and_extension_declare_the_same_api():
    declared = stub_names()
    # Typing helpers, not runtime objects.
    stub_only = {"Settings", "RunSettings", "SettingInfo", "ChainJoint"}
    public = {n for n in dir(_aloa) if not n.startswith("_")} | {"__version__"}
    assert public == set(declared) - stub_only - {
        n for n in declared if n[0] == "_" and n != "__version__"
    }
    for name, members in declared.items():
        if name in stub_only or not members:
            continue
        runtime = {m for m in dir(getattr(_aloa, name)) if not m.startswith("_")}
        assert members - {"__init__", "__new__", "__len__"} == runtime, name


def test_public_names_are_reexported():
    for name in aloa.__all__:
        assert hasattr(aloa, name), name
    assert aloa.Robot is _aloa.Robot and aloa.AloaError is _aloa.AloaError
    assert isinstance(aloa.__version__, str)


def test_py_typed_marker_ships():
    assert STUB.with_name("py.typed").exists()


def test_import_does_not_load_matplotlib():
    code = "import sys, aloa; assert 'matplotlib' not in sys.modules; aloa.plot; print('ok')"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"


def test_command_line_entry_point_runs():
    out = subprocess.run(
        [sys.executable, "-m", "aloa.cli", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == f"aloa {aloa.__version__}"
    bad = subprocess.run([sys.executable, "-m", "aloa.cli", "fly"], capture_output=True, text=True)
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
