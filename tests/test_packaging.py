"""The project as a package: a wheel, installed into a fresh venv, runs a scenario from elsewhere.

The wheel is built from a copy of the sources (setuptools writes ``build/`` and ``*.egg-info``
where it builds), installed with ``--no-deps`` into a new venv that sees the shared venv's
site-packages through a ``.pth`` file (no network), and used from a directory outside the
repository: ``python -m pyharness run`` with the compiled core (built from the installed C
sources into a fresh cache), the console scripts, and ``fmuexport export`` (the framework's C
files as package data).  Nothing may be written into the installed packages.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from tests.conftest import absolute_paths

ROOT = Path(__file__).resolve().parents[1]


def _files(directory: Path) -> set[str]:
    return {str(p.relative_to(directory)) for p in directory.rglob("*")
            if "__pycache__" not in p.parts}


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """A fresh venv with the project's wheel in it: its python and its site-packages."""
    pytest.importorskip("setuptools", reason="setuptools builds the wheel (requirements.txt pins it)")
    work = tmp_path_factory.mktemp("packaging")
    source = work / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, source / name)
    for package in ("fmuexport", "pyharness", "sspsystem"):
        shutil.copytree(ROOT / package, source / package, ignore=shutil.ignore_patterns("__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-build-isolation", "--no-deps",
                    "--wheel-dir", str(work / "dist"), str(source)], check=True)
    wheels = list((work / "dist").glob("hexlow-*.whl"))
    assert len(wheels) == 1, wheels

    venv = work / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    purelib = Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                  check=True, capture_output=True, text=True).stdout.strip())
    # the dependencies from the shared venv: after the fresh venv's own site-packages on sys.path
    shared = [sysconfig.get_path("purelib"), *site.getsitepackages()]
    (purelib / "shared-venv.pth").write_text("\n".join(dict.fromkeys(shared)) + "\n")
    subprocess.run([python, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", str(wheels[0])],
                   check=True)
    return python, purelib


def _env(tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["XDG_CACHE_HOME"] = str(tmp / "cache")
    return env


def test_wheel_holds_the_packages_and_their_c_sources(installed):
    _, purelib = installed
    for path in ("pyharness/core/stepper.c", "pyharness/core/csvrows.c", "pyharness/core/logproxy.c",
                 "fmuexport/backend/framework/fmi2Functions.c", "fmuexport/backend/framework/cosimulation.c",
                 "fmuexport/backend/framework/cosimulation.h", "fmuexport/backend/framework/model.h",
                 "pyharness/results.py", "fmuexport/export.py"):
        assert (purelib / path).is_file(), f"{path} is not in the installed wheel"


def test_installed_pyharness_runs_a_scenario_elsewhere(installed, hexlow_fmus, tmp_path):
    python, purelib = installed
    before = _files(purelib / "pyharness") | _files(purelib / "fmuexport")
    fmus = next(iter(hexlow_fmus.values())).parent
    # case 1's first half second, its FMUs from the session's build; its [checks] (the last tables)
    # judge a full flight
    text = (ROOT / "scenarios" / "case1_takeoff.toml").read_text().split("\n[checks")[0]
    assert '"../fmus/' in text and '"../controllers.toml"' in text
    (tmp_path / "takeoff.toml").write_text(absolute_paths(text, fmus))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = _env(tmp_path)

    where = subprocess.run([python, "-c", "import pyharness, fmuexport; print(pyharness.__file__); "
                            "print(fmuexport.__file__)"], cwd=elsewhere, env=env, check=True,
                           capture_output=True, text=True).stdout.split()
    assert all(Path(p).is_relative_to(purelib) for p in where), where

    run = subprocess.run([python, "-m", "pyharness", "run", str(tmp_path / "takeoff.toml"), "--out", "out",
                          "--set", "run.stop_time=0.5", "--quiet"],
                         cwd=elsewhere, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "compiled core unavailable" not in run.stderr, run.stderr
    assert list((tmp_path / "cache" / "hexlow").glob("stepper-*.so")), "the core was not compiled"
    assert (elsewhere / "out" / "results.csv").stat().st_size > 0
    assert '"completed"' in (elsewhere / "out" / "run.json").read_text()

    for script in ("pyharness", "fmuexport"):
        help_ = subprocess.run([python.parent / script, "--help"], cwd=elsewhere, env=env,
                               capture_output=True, text=True)
        assert help_.returncode == 0 and "usage" in help_.stdout, (script, help_.stderr)
    assert _files(purelib / "pyharness") | _files(purelib / "fmuexport") == before, \
        "the run wrote into the installed packages"


def test_installed_fmuexport_exports_with_its_framework(installed, tmp_path):
    python, purelib = installed
    before = _files(purelib / "fmuexport")
    model = ROOT / "tests" / "models" / "ExporterTests"
    run = subprocess.run([python.parent / "fmuexport", "export", str(model), "--class", "ExporterTests.FirstOrder",
                          "--out", str(tmp_path / "out"), "--platforms", "linux64"],
                         cwd=tmp_path, env=_env(tmp_path), capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "out" / "FirstOrder.fmu").is_file()
    assert _files(purelib / "fmuexport") == before, "the export wrote into the installed package"
