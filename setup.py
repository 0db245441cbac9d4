"""Builds the levysim Python package: the extension levysim._levysim through the project's
CMake build (the same libraries as the CLI), the pure-Python API in python/levysim, and a
copy of the shipped worlds as package data.

LEVYSIM_CMAKE_BUILD_DIR reuses a configured build folder (tools/test passes its Release
build, so only the extension is compiled); otherwise build-python/ is configured. Either
way the extension is built for the interpreter running pip (the one behind the venv).
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = pathlib.Path(__file__).resolve().parent
(ROOT / "build").mkdir(exist_ok=True)  # setuptools' egg-info goes there (a fresh clone has none)
VERSION = re.search(r"project\(levysim VERSION ([0-9.]+)",
                    (ROOT / "CMakeLists.txt").read_text()).group(1)


class CopyWorlds(build_py):
    """Ships worlds/ (with the vehicle presets) inside the package: levysim.data_dir()."""

    def run(self):
        super().run()
        dest = pathlib.Path(self.build_lib) / "levysim" / "data" / "worlds"
        if dest.exists():
            shutil.rmtree(dest)
        shutil.copytree(ROOT / "worlds", dest)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(os.environ.get("LEVYSIM_CMAKE_BUILD_DIR") or ROOT / "build-python")
        # The interpreter behind a venv: the one whose headers and ABI the module needs.
        python = os.path.realpath(getattr(sys, "_base_executable", None) or sys.executable)
        cache = build / "CMakeCache.txt"
        args = ["cmake", "-S", str(ROOT), "-B", str(build), "-DLEVYSIM_PYTHON=ON"]
        if not cache.exists():
            args += ["-DCMAKE_BUILD_TYPE=Release", "-DLEVYSIM_TESTS=OFF"]
        # A build folder configured for another interpreter is pointed at this one (a
        # module for the wrong ABI would only fail at import).
        cached = re.search(r"^Python_EXECUTABLE:\w+=(.*)$",
                           cache.read_text() if cache.exists() else "", re.M)
        if not cached or os.path.realpath(cached.group(1)) != python:
            args.append(f"-DPython_EXECUTABLE={python}")
        subprocess.check_call(args)
        subprocess.check_call(["cmake", "--build", str(build), "--target", "levysim_python",
                               "-j", str(os.cpu_count() or 2)])
        built = build / "python" / "levysim" / ("_levysim" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.exists():
            raise RuntimeError(f"{built} was not built (is pybind11-dev installed?)")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(
    name="levysim",
    version=VERSION,
    description="Memoryless Lévy-walk search for sparse clustered rewards: exact searcher, "
                "Bullet quadrotor, sweeps and renders",
    license="BSD-3-Clause",
    python_requires=">=3.9",
    install_requires=["numpy", "pandas"],
    packages=["levysim"],
    package_dir={"": "python"},
    ext_modules=[Extension("levysim._levysim", sources=[])],
    cmdclass={"build_ext": CMakeBuild, "build_py": CopyWorlds},
    zip_safe=False,
    # setuptools' own scratch space, apart from the CMake build folders.
    options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build"}},
)
