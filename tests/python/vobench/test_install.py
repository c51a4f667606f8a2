"""`cmake --install` of the vobench package into a prefix, imported from there the ways
docs/python.md gives: Debian's interpreter with PYTHONPATH, a venv made with
--system-site-packages and a .pth file, and a venv used as the prefix itself. Each import runs in
a fresh interpreter outside the build tree, with no PYTHONPATH of the build, and evaluates a
generated drive (the compiled part works, NumPy comes from Debian).

CTest passes VO_BENCH_CMAKE (the cmake that configured the build) and VO_BENCH_BUILD_DIR."""

import os
import pathlib
import subprocess
import sys

import pytest

from conftest import ROOT

CMAKE = os.environ.get("VO_BENCH_CMAKE", "cmake")
BUILD = pathlib.Path(os.environ.get("VO_BENCH_BUILD_DIR", str(ROOT / "build")))
PACKAGES = "lib/python%d.%d/dist-packages" % sys.version_info[:2]

CHECK = """
import sys, numpy, vobench
truth = vobench.synthetic.random_drive(400, 3)
result = vobench.evaluate(truth, vobench.synthetic.noisy_estimate(truth, 4), align="sim3")
print(vobench.__file__)
print(numpy.__file__)
print(result["sequences"][0]["frames"], len(result.arrays[0].ape))
"""


def install(prefix):
    if not (BUILD / "CMakeCache.txt").is_file():
        pytest.skip("no configured build at %s" % BUILD)
    result = subprocess.run([CMAKE, "--install", str(BUILD), "--component", "python", "--prefix", str(prefix)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    package = prefix / PACKAGES / "vobench"
    # The package as the build tree assembles it.
    assembled = BUILD / "python" / "vobench"
    assert sorted(p.name for p in package.glob("*.py")) == sorted(p.name for p in assembled.glob("*.py"))
    assert len(list(package.glob("_core.*.so"))) == 1
    return prefix / PACKAGES


def clean_environment(**extra):
    """The environment without anything that points at the build tree."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env.update(extra)
    return env


def imported_from(python, cwd, env):
    result = subprocess.run([str(python), "-c", CHECK], capture_output=True, text=True, cwd=cwd, env=env)
    assert result.returncode == 0, result.stderr
    module, numpy_file, counts = result.stdout.splitlines()
    assert counts == "400 400"
    return pathlib.Path(module), numpy_file


def make_venv(path):
    result = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(path)],
                            capture_output=True, text=True)
    if result.returncode != 0:
        pytest.skip("cannot make a venv with %s (Debian: python3-venv): %s" % (sys.executable, result.stderr))
    return path / "bin" / "python"


def test_debian_python_with_pythonpath(tmp_path):
    packages = install(tmp_path / "prefix")
    module, numpy_file = imported_from(sys.executable, tmp_path, clean_environment(PYTHONPATH=str(packages)))
    assert module == packages / "vobench" / "__init__.py"
    assert numpy_file.startswith("/usr/lib/python3/dist-packages/")
    # Without it, the installed copy is not found (the prefix is not on sys.path by itself).
    result = subprocess.run([sys.executable, "-c", "import vobench; print(vobench.__file__)"], capture_output=True,
                            text=True, cwd=tmp_path, env=clean_environment())
    assert str(packages) not in result.stdout


def test_venv_with_system_site_packages_and_pth(tmp_path):
    packages = install(tmp_path / "prefix")
    python = make_venv(tmp_path / "venv")
    site_packages = tmp_path / "venv" / ("lib/python%d.%d/site-packages" % sys.version_info[:2])
    (site_packages / "vobench.pth").write_text(str(packages) + "\n")
    module, numpy_file = imported_from(python, tmp_path, clean_environment())
    assert module == packages / "vobench" / "__init__.py"
    assert numpy_file.startswith("/usr/lib/python3/dist-packages/")  # Debian's, through --system-site-packages


def test_venv_as_the_prefix(tmp_path):
    venv = tmp_path / "venv"
    python = make_venv(venv)
    packages = install(venv)
    # Debian's site.py puts PREFIX/lib/python3.X/dist-packages of a venv on sys.path: nothing else to do.
    module, _ = imported_from(python, tmp_path, clean_environment())
    assert module == packages / "vobench" / "__init__.py"
