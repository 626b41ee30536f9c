"""The wheel: ``python -m build`` makes one that installs and runs on its own.

Issue 19, item 7. The wheel must carry the MJCF models (force-included from
the top-level ``models/`` as ``halfcar_mj/models``), the shipped scenarios and
sweeps, and the licence; installed into a fresh virtual environment, its
``halfcar validate`` must pass from a folder outside the repository.

To stay fast, the fresh venv does not download the dependencies again: a
``.pth`` file puts the site-packages of the interpreter running the tests
*after* the venv's own, so numpy, MuJoCo and the rest come from there, while
``halfcar_mj`` itself must come from the wheel (asserted: its ``__file__`` lies
inside the new venv, and the repository is on no path). pip still resolves the
wheel's declared dependencies against what it sees, offline (``--no-index``),
so a dependency missing from the environment fails the install.
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def _clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYTHONSTARTUP")}
    env["MPLBACKEND"] = "Agg"
    return env


def _run(cmd: list[str], cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, env=_clean_env(), capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, (f"{' '.join(map(str, cmd))} exited {proc.returncode}:\n"
                                  f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel built from the working tree by ``python -m build --wheel``."""
    out = tmp_path_factory.mktemp("dist")
    _run([sys.executable, "-m", "build", "--wheel", "--outdir", str(out), str(ROOT)], cwd=out)
    wheels = sorted(out.glob("halfcar_mj-*.whl"))
    assert len(wheels) == 1, f"expected one wheel in {out}, found {[w.name for w in wheels]}"
    return wheels[0]


def test_wheel_holds_models_scenarios_and_licence(wheel: Path):
    names = set(zipfile.ZipFile(wheel).namelist())
    for xml in sorted((ROOT / "models").glob("*.xml")):
        assert f"halfcar_mj/models/{xml.name}" in names, f"{xml.name} missing from the wheel"
    for folder in ("scenarios", "sweeps"):
        shipped = sorted((ROOT / "halfcar_mj" / folder).glob("*.toml"))
        assert shipped, folder
        for toml in shipped:
            assert f"halfcar_mj/{folder}/{toml.name}" in names, f"{folder}/{toml.name} missing"
    # the PEP 561 marker, the shipped policies and road files (package data)
    assert "halfcar_mj/py.typed" in names
    for data in sorted((ROOT / "halfcar_mj" / "data").rglob("*.*")):
        rel = data.relative_to(ROOT).as_posix()
        assert rel in names, f"{rel} missing from the wheel"
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), sorted(names)[-10:]
    meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
    text = zipfile.ZipFile(wheel).read(meta).decode()
    assert "License-Expression: MIT" in text
    assert "Project-URL: Homepage, https://github.com/halfcar-mj/halfcar-mj" in text
    assert "Classifier: " in text and "Keywords: " in text
    # nothing from the repository's tests or scripts
    assert not [n for n in names if n.startswith(("tests/", "scripts/", "docs/"))]


def test_wheel_installs_and_validates_outside_the_repo(wheel: Path, tmp_path: Path):
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    site = Path(_run([str(py), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                     cwd=tmp_path).stdout.strip())
    # the dependencies of the running interpreter, after the venv's own site-packages
    deps = [sysconfig.get_path("purelib"), sysconfig.get_path("platlib")]
    (site / "_test_deps.pth").write_text("\n".join(dict.fromkeys(deps)) + "\n")
    _run([str(py), "-m", "pip", "install", "--no-index", "--disable-pip-version-check",
          "--quiet", str(wheel)], cwd=tmp_path)
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    where = _run([str(py), "-c", "import sys, halfcar_mj; print(halfcar_mj.__file__); "
                  "print(halfcar_mj.__version__); print('\\n'.join(sys.path))"], cwd=outside)
    file, version, *path = where.stdout.splitlines()
    assert Path(file).resolve().is_relative_to(env_dir.resolve()), file
    assert str(ROOT) not in path, "the repository is on the fresh venv's path"
    assert version == _pyproject_version()
    models = Path(file).parent / "models"
    assert (models / "halfcar.xml").is_file() and (models / "full_car.xml").is_file()
    proc = _run([str(env_dir / "bin" / "halfcar"), "validate", "--vehicle", "quarter"],
                cwd=outside)
    assert "fail" not in proc.stdout.lower(), proc.stdout
    _run([str(env_dir / "bin" / "halfcar"), "scenarios"], cwd=outside)


def _pyproject_version() -> str:
    import tomllib

    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
