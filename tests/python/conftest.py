# The Python module's tests. They run under Debian's /usr/bin/python3 against the build
# tree (the ctest entry "python" sets PYTHONPATH to build/python and FLUORAY_BINARY to
# the fluoray executable, so every comparison with the CLI uses the same build).
# `import fluoray` failing is an error, never a skip.
import os
import shutil
import subprocess

import pytest

import fluoray  # noqa: F401


def _binary():
    b = os.environ.get("FLUORAY_BINARY")
    if not b:
        here = os.path.dirname(os.path.abspath(__file__))
        b = os.path.join(here, "..", "..", "build", "fluoray")
    return b


@pytest.fixture(scope="session")
def cli():
    """Runs the fluoray executable; returns its stdout, raising on a non-zero exit."""
    binary = _binary()
    if not os.path.exists(binary):
        pytest.fail(f"FLUORAY_BINARY {binary} does not exist (build the fluoray target)")

    def run(*args):
        r = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"fluoray {' '.join(map(str, args))}: {r.stderr.strip()}")
        return r.stdout

    return run


@pytest.fixture(scope="session")
def data_dir():
    d = os.environ.get("FLUORAY_DATA_DIR")
    if not d:
        d = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared",
                         "data")
    if not os.path.isdir(d):
        pytest.skip(f"no real data at {d} (FLUORAY_DATA_DIR)")
    return d
