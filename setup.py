"""Builds the extension modules of the package idvo with the project's CMake.

pip install --no-build-isolation .       configures a CMake tree under build/setuptools
IDVO_BUILD_DIR=build pip install ...     reuses a configured build tree (its target
                                         idvo_python) instead
IDVO_CMAKE_ARGS="-DFOO=bar"              extra arguments for the configure step
"""

import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

ROOT = pathlib.Path(__file__).resolve().parent


def version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(idvo VERSION ([0-9.]+)", text).group(1)


class BuildWithCMake(build_py):
    """build_py, plus the CMake target idvo_python, whose modules join the package."""

    def run(self):
        super().run()
        build_dir = os.environ.get("IDVO_BUILD_DIR")
        if build_dir:
            build_dir = pathlib.Path(build_dir).resolve()
        else:
            build_dir = ROOT / "build" / "setuptools" / "cmake"
            if not (build_dir / "CMakeCache.txt").exists():
                generator = ["-G", "Ninja"] if shutil.which("ninja") else []
                self.spawn(["cmake", "-S", str(ROOT), "-B", str(build_dir), *generator,
                            "-DCMAKE_BUILD_TYPE=Release", "-DIDVO_BUILD_TESTS=OFF",
                            "-DIDVO_BUILD_BENCH=OFF", "-DIDVO_WITH_TORCH=OFF",
                            f"-DPython3_EXECUTABLE={sys.executable}",
                            *shlex.split(os.environ.get("IDVO_CMAKE_ARGS", ""))])
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(min(os.cpu_count() or 1, 2)))
        self.spawn(["cmake", "--build", str(build_dir), "--target", "idvo_python", "-j", jobs])
        built = build_dir / "python" / "idvo"
        modules = sorted(built.glob("_idvo*.so"))
        if not modules:
            raise RuntimeError(f"{built}: no extension module was built")
        target = pathlib.Path(self.build_lib) / "idvo"
        target.mkdir(parents=True, exist_ok=True)
        for module in modules:
            self.copy_file(str(module), str(target / module.name))


class BinaryDistribution(Distribution):
    """The wheel holds compiled modules: tag it for this platform and interpreter."""

    def has_ext_modules(self):
        return True


setup(
    version=version(),
    packages=["idvo"],
    package_dir={"": "python"},
    cmdclass={"build_py": BuildWithCMake},
    distclass=BinaryDistribution,
    zip_safe=False,
)
