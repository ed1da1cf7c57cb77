"""The checks `ros2 pkg create` puts in every ament_python package, run by `make test`.

flake8 with ament_flake8's configuration (ament_lint's ament_flake8.ini: max line length 99,
extend-ignore C816, D100-D107, D203, D212, D404, I202) and pep257 as ament_pep257 runs it
(pydocstyle, pep257 convention, ignoring D100-D107, D203, D212, D404).

The files listed under ``*_DEBT`` did not pass when the checks were introduced (mostly lines of
100-130 characters and one-line docstring style). They are the debt to pay off, not an
exemption: a listed file that passes fails the test until it is taken off the list, so the list
only shrinks, and every file not listed (all new files among them) must pass. The debt is paid:
both lists are empty, so every file must pass.
"""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FLAKE8_ARGS = ["--max-line-length", "99", "--extend-ignore",
               "C816,D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404,I202"]
PEP257_IGNORE = "D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404"

FLAKE8_DEBT: set[str] = set()

PEP257_DEBT: set[str] = set()


def _python_files() -> list[str]:
    out = subprocess.run(["git", "ls-files", "*.py"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:  # not a git checkout (an installed copy): walk the tree
        folders = ("prehensile_push", "sim_bridge", "test", "launch")
        return sorted(str(p.relative_to(ROOT)) for d in folders for p in (ROOT / d).rglob("*.py"))
    return sorted(f for f in out.stdout.split() if (ROOT / f).exists())


def _failing(command: list[str], files: list[str]) -> dict[str, list[str]]:
    out = subprocess.run(command + files, cwd=ROOT, capture_output=True, text=True)
    failing: dict[str, list[str]] = {}
    for line in out.stdout.splitlines():
        if ".py:" in line and not line.startswith(" "):
            failing.setdefault(line.split(":", 1)[0], []).append(line)
    return failing


@pytest.mark.parametrize("tool, debt", [("flake8", FLAKE8_DEBT), ("pep257", PEP257_DEBT)])
def test_style(tool, debt):
    pytest.importorskip("flake8" if tool == "flake8" else "pydocstyle")
    files = _python_files()
    if tool == "flake8":
        command = [sys.executable, "-m", "flake8", *FLAKE8_ARGS]
    else:
        command = [sys.executable, "-m", "pydocstyle", "--convention=pep257",
                   f"--add-ignore={PEP257_IGNORE}"]
    failing = _failing(command, files)
    new = {f: lines[:3] for f, lines in failing.items() if f not in debt}
    assert not new, f"{tool}: files outside the debt list must pass: {new}"
    paid = sorted(f for f in debt if f in files and f not in failing)
    assert not paid, f"{tool}: these pass now, take them off {tool.upper()}_DEBT: {paid}"
