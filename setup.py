# `pip install --no-build-isolation .` (offline, with Debian's setuptools): builds the
# _fluoray extension with the repository's own CMake build (Release, the module's target
# alone, for the interpreter running pip) and installs the fluoray package with it.
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.join(HERE, "build-pip")
        subprocess.check_call([
            "cmake", "-S", HERE, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
            "-DFLUORAY_BUILD_TESTS=OFF", "-DFLUORAY_BUILD_BENCH=OFF",
            f"-DPython_EXECUTABLE={sys.executable}"])
        subprocess.check_call(["cmake", "--build", build, "--target", "_fluoray", "-j",
                               str(os.cpu_count() or 2)])
        built = glob.glob(os.path.join(build, "python", "fluoray", "_fluoray*.so"))
        if not built:
            raise RuntimeError("the CMake build made no _fluoray module")
        out = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        shutil.copyfile(built[0], out)


setup(
    name="fluoray",
    version="0.1.0",
    description="FluoRender's volume rendering on the CPU, from NumPy arrays and files",
    packages=["fluoray"],
    package_dir={"fluoray": "python/fluoray"},
    ext_modules=[Extension("fluoray._fluoray", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
)
