"""Running YADE's scripts (yade_scripts/) from a test, and the small deposition of the
YADE tests.

The tests that start YADE are skipped when `yade` is not on PATH (needs_yade); `make yade`
installs it, and CI (.ci/run) does so before `make test`, so there none is skipped.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from analysis.paths import REPO_ROOT

YADE = shutil.which("yade")
YADE_BATCH = shutil.which("yade-batch")
needs_yade = pytest.mark.skipif(
    YADE is None, reason="yade is not installed: `make yade` installs Debian's yade 2023.02a "
                         "(as .ci/run does)")
POWDERPACK = [sys.executable, "-m", "powderpack.cli"]
SCRIPTS = REPO_ROOT / "yade_scripts"
# the small deposition of the YADE tests: 189 particles of sample i, seed 3, in a 4 <d>
# box (YADE's periodic cell must be more than twice the largest sphere, 1.6 <d> here),
# bed 2.5 <d>, at Y/10^4 so that dt is 63 ns.  Not softer: at Y/10^5 (overlaps 4.6 times
# deeper, dt 2.5 times longer) one of three YADE depositions of these particles stops on a
# floor contact that is not along z, a sphere on a seam of the floor boxes.
SMALL = ["--sample", "i", "--seed", "3", "--box-factor", "4", "--bed-depth-factor", "2.5",
         "--stiffness-scale", "1e-4"]
SMALL_CONFIG = {"sample": "i", "seed": 3, "box_factor": 4.0, "bed_depth_factor": 2.5,
                "stiffness_scale": 1e-4}


def yade(*args, env=None, timeout=600):
    """Run a YADE script (one thread, nice 10); returns the completed process."""
    return subprocess.run(["nice", "-n", "10", YADE, "-j1", "-n", "-x", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, cwd=REPO_ROOT,
                          env=dict(os.environ, **(env or {})))


def result_line(proc) -> dict:
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[len("RESULT "):])
    raise AssertionError(f"no RESULT line:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
