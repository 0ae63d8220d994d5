"""Builds the `_core` extension with the project's CMake (the release preset, or the build folder
in IMAPSIM_BUILD_DIR) and packages it with python/imapsim. An already built tree is reused, so
after the README's first command this only links what changed."""
import glob
import os
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

ROOT = os.path.dirname(os.path.abspath(__file__))


class BuildWithCMake(build_py):
    def run(self):
        build_dir = os.environ.get("IMAPSIM_BUILD_DIR", os.path.join(ROOT, "build", "release"))
        if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
            subprocess.check_call(["cmake", "--preset", "release"], cwd=ROOT)
        jobs = str(os.cpu_count() or 1)
        subprocess.check_call(["cmake", "--build", build_dir, "--target", "_core", "-j", jobs], cwd=ROOT)
        super().run()
        built = glob.glob(os.path.join(build_dir, "python", "imapsim", "_core*.so"))
        if not built:
            raise RuntimeError(f"no _core extension under {build_dir}/python/imapsim after the build")
        target = os.path.join(self.build_lib, "imapsim")
        os.makedirs(target, exist_ok=True)
        shutil.copy2(built[0], target)


class BinaryDistribution(Distribution):
    def has_ext_modules(self):  # the wheel holds a compiled extension: platform-specific
        return True


setup(packages=["imapsim"], package_dir={"imapsim": "python/imapsim"},
      cmdclass={"build_py": BuildWithCMake}, distclass=BinaryDistribution)
