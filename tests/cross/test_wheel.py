"""The package as a user installs it: the wheel, in a fresh virtual environment, first with
only the ``robust`` extra (dexlib.robust imports and solves; mujoco is absent), then with ``sim``
(the shipped models and controllers run a 1 s scenario).  Versions are held to
environment.txt's pins, so the wheel is tested against what every result was produced with."""
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from dexlib.paths import ROOT

pytestmark = pytest.mark.slow


def _run(args, **kw):
    out = subprocess.run(args, capture_output=True, text=True, timeout=600, **kw)
    assert out.returncode == 0, f"{args[:3]}... failed:\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}"
    return out.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(python of a fresh venv, the wheel): the venv starts with pip alone."""
    tmp = tmp_path_factory.mktemp("wheel")
    # built from a copy: setuptools writes build/ and *.egg-info next to the sources
    src = tmp / "src"
    junk = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "models", src / "models", ignore=junk)
    shutil.copytree(ROOT / "dexlib", src / "dexlib", symlinks=True, ignore=junk)
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
          "-w", str(tmp / "dist"), str(src)])
    wheel = next((tmp / "dist").glob("dexlib-*.whl"))
    venv.create(tmp / "venv", with_pip=True)
    return tmp / "venv" / "bin" / "python", wheel, tmp


def _pip_install(py: Path, spec: str):
    _run([str(py), "-m", "pip", "install", "--quiet", "--only-binary=:all:",
          "-c", str(ROOT / "environment.txt"), spec])


ROBUST = """
import importlib.util, control as ct, numpy as np
from dexlib.robust import hinfnorm, ureal, feedback, robstab
assert importlib.util.find_spec("mujoco") is None, "the robust extra must not bring mujoco"
g, _ = hinfnorm(ct.ss(ct.tf([1], [1, 2, 1])))
print(round(float(g), 6))
"""

SIM = """
import os
from dexlib import sim, paths
r = sim.run(sim.Scenario(duration=1.0))
print(r.status, len(r.df), paths.MODELS.is_relative_to(paths.__file__.rsplit("/", 1)[0]))
"""


def test_wheel_with_the_robust_extra_imports_the_toolbox_alone(installed, tmp_path):
    py, wheel, _ = installed
    _pip_install(py, f"{wheel}[robust]")
    # run outside the checkout, so that the installed package is the one imported
    assert _run([str(py), "-c", ROBUST], cwd=tmp_path).strip() == "1.0"      # ||1/(s+1)^2||_inf = 1


def test_wheel_with_the_sim_extra_runs_a_scenario_on_its_shipped_models(installed, tmp_path):
    py, wheel, _ = installed
    _pip_install(py, f"{wheel}[sim]")
    out = _run([str(py), "-c", SIM], cwd=tmp_path, env={"MUJOCO_GL": "egl", "PATH": "/usr/bin:/bin",
                                                          "DEXROBUST_DATA": str(tmp_path / "out")})
    status, rows, shipped = out.split()
    assert status == "ok" and int(rows) == 501 and shipped == "True"
