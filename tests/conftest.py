"""Fixtures and set-up shared by the test modules of several folders."""
from __future__ import annotations

import subprocess
import sys

import pytest

from analysis.paths import REPO_ROOT
from powderpack.engine import ensure_plugin
from tests.helpers.yade import POWDERPACK, SMALL

# yade_scripts/ is not a package: its scripts import ppyade from their own folder, and so
# do the tests
sys.path.insert(0, str(REPO_ROOT / "yade_scripts"))


@pytest.fixture
def plugin(request):
    """The plugin, built if stale, before each test that needs it (marked lammps); the
    NumPy-only tests of a module that uses this fixture run without it.  The modules whose
    tests call the compiled law use it for every test:
    ``pytestmark = pytest.mark.usefixtures("plugin")``."""
    if request.node.get_closest_marker("lammps"):
        return ensure_plugin()


@pytest.fixture(scope="package")
def small_particles(tmp_path_factory):
    """`powderpack particles` of the small deposition (SMALL): particles.data + params.json."""
    out = tmp_path_factory.mktemp("small") / "particles"
    subprocess.run(POWDERPACK + ["particles", *SMALL, "--out", str(out)],
                   check=True, cwd=REPO_ROOT, capture_output=True)
    return out
