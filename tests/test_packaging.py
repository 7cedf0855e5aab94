"""Packaging: the wheel carries the models and scenarios, and they are found from it."""

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """Build a wheel from a copy of the source tree (no network: no build isolation)."""
    pytest.importorskip("setuptools")
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for name in ("drake_nav", "models"):
        shutil.copytree(ROOT / name, src / name, ignore=ignore)
    out = tmp / "dist"
    cmd = [
        sys.executable,
        "-m",
        "pip",
        "wheel",
        "--no-deps",
        "--no-build-isolation",
        "--no-index",
        "-w",
        str(out),
        str(src),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (path,) = out.glob("drake_nav-*.whl")
    return path


def test_wheel_contains_models_and_scenarios(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for model in sorted((ROOT / "models").iterdir()):
        if model.suffix in (".sdf", ".urdf", ".xml"):
            assert f"drake_nav/models/{model.name}" in names
    assert "drake_nav/models/package.xml" in names
    for scenario in (ROOT / "drake_nav" / "scenarios").glob("*.yaml"):
        assert f"drake_nav/scenarios/{scenario.name}" in names
    assert any(re.match(r"drake_nav-.*\.dist-info/entry_points.txt", n) for n in names)


def test_installed_wheel_finds_its_data(wheel, tmp_path):
    """Unpacked as pip would install it, away from the source tree, the data is found."""
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    code = (
        "import drake_nav, drake_nav.resources as r;"
        "print(drake_nav.__file__);"
        "print(r.models_dir());"
        "print(drake_nav.load_scenario('head_on').source)"
    )
    env = dict(os.environ, PYTHONPATH=str(site))
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.split()
    assert all(line.startswith(str(site)) for line in lines), lines
