"""The installed forms of idvo work away from the build tree: `cmake --install` into a
temporary prefix, the Debian package (`cpack -G DEB`, unpacked with dpkg -x), and
`pip install --no-build-isolation` (reusing this build's CMake tree). Each one imports and runs
the README's KITTI 00 example with the numbers of the build's own package; the installed CMake
package is found and linked by a separate project.
"""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

SOURCE = pathlib.Path(os.environ["IDVO_SOURCE_DIR"])
BUILD = pathlib.Path(os.environ["IDVO_BINARY_DIR"])
PYTHON_DIR = os.environ["IDVO_PYTHON_INSTALL_DIR"]  # relative to the prefix
SHARED = pathlib.Path(os.environ.get("IDVO_SHARED_DATA", SOURCE.parent / "shared" / "data"))
EXAMPLE = SOURCE / "python" / "examples" / "kitti_00.py"


def run(*args, env=None, cwd=None):
    proc = subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env, cwd=cwd)
    assert proc.returncode == 0, f"{args}: {proc.stdout}\n{proc.stderr}"
    return proc.stdout


def isolated_env(site):
    """An environment that sees `site` and not the build tree's package."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    env["PYTHONNOUSERSITE"] = "1"
    return env


def check_package(site, tmp_path):
    """Imports idvo from `site` (and from nowhere else) and runs the example."""
    env = isolated_env(site)
    where = run(sys.executable, "-c", "import idvo, idvo.store; print(idvo.__file__)", env=env,
                cwd=tmp_path)
    assert pathlib.Path(where.strip()).is_relative_to(site), where
    if not SHARED.is_dir():
        pytest.skip(f"real data not found at {SHARED}: the example was not run")
    installed = run(sys.executable, EXAMPLE, SHARED, env=env, cwd=tmp_path)
    built = run(sys.executable, EXAMPLE, SHARED, env=isolated_env(BUILD / "python"), cwd=tmp_path)
    assert installed == built and "t_rel 0.6997 %" in installed


def test_cmake_install_into_a_prefix(tmp_path):
    prefix = tmp_path / "prefix"
    run("cmake", "--install", BUILD, "--prefix", prefix)
    assert (prefix / "bin" / "idvo").is_file()
    assert "idvo " in run(prefix / "bin" / "idvo", "--version")
    assert (prefix / "lib" / "cmake" / "idvo" / "idvoConfig.cmake").is_file()
    check_package(prefix / PYTHON_DIR, tmp_path)

    # A separate CMake project finds idvo::evaluate in the prefix and links it.
    consumer = tmp_path / "consumer"
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    run("cmake", "-S", SOURCE / "tests" / "package" / "consumer", "-B", consumer, *generator,
        f"-DCMAKE_PREFIX_PATH={prefix}")
    run("cmake", "--build", consumer, "-j", "2")
    gt = tmp_path / "gt.txt"
    pred = tmp_path / "pred.txt"
    gt.write_text("".join(f"1 0 0 0 0 1 0 0 0 0 1 {i}\n" for i in range(61)))
    pred.write_text("".join(f"1 0 0 0 0 1 0 0 0 0 1 {i * 1.02!r}\n" for i in range(61)))
    assert run(consumer / "consumer", gt, pred).startswith("windows=57 ")


def test_debian_package(tmp_path):
    if not shutil.which("cpack") or not shutil.which("dpkg-deb"):
        pytest.skip("cpack or dpkg-deb missing")
    run("cpack", "-G", "DEB", "-B", tmp_path / "deb", "--config", BUILD / "CPackConfig.cmake")
    debs = list((tmp_path / "deb").glob("idvo_*.deb"))
    assert len(debs) == 1, debs
    depends = run("dpkg-deb", "-f", debs[0], "Depends")
    for package in ("python3-numpy", "libopencv-core", "libhdf5", "libc6"):
        assert package in depends, depends
    contents = run("dpkg-deb", "-c", debs[0])
    assert "./usr/bin/idvo\n" in contents and "./usr/bin/idvo-data\n" in contents
    assert f"./usr/{PYTHON_DIR}/idvo/__init__.py" in contents
    root = tmp_path / "root"
    run("dpkg", "-x", debs[0], root)
    assert "idvo " in run(root / "usr" / "bin" / "idvo", "--version")
    check_package(root / "usr" / PYTHON_DIR, tmp_path)


def test_pip_install(tmp_path):
    # A copy of what setup.py reads, so that nothing is written into the source tree.
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "setup.py", "setup.cfg", "CMakeLists.txt", "README.md"):
        shutil.copy(SOURCE / name, source / name)
    shutil.copytree(SOURCE / "python", source / "python",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    env = dict(os.environ, IDVO_BUILD_DIR=str(BUILD), PIP_NO_INDEX="1",
               PIP_DISABLE_PIP_VERSION_CHECK="1")
    site = tmp_path / "site"
    run(sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--target",
        site, source, env=env, cwd=tmp_path)
    assert list((site / "idvo").glob("_idvo.*.so"))
    assert list(site.glob("idvo-*.dist-info"))
    check_package(site, tmp_path)
