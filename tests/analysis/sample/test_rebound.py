"""The share of a deposition thrown back up (analysis.sample.rebound) on snapshots with a
known answer: particles counted above the final bed plus one diameter, frames before the
column has landed ignored, the landing time the root of H = U0 t + g t^2 / 2."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.sample.rebound import landing_time_s, rebound_share, run_rebound_share, share_above
from tests.helpers.beds import write_dump

G = 9.81
BOX = ((0.0, 1e-4), (0.0, 1e-4), (0.0, 1e-3))


def test_share_above_counts_centres_strictly_above():
    z = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    assert share_above(z, 3.0) == pytest.approx(2 / 5, abs=1e-15)
    assert math.isnan(share_above([], 0.0))


def test_frames_before_the_landing_are_ignored():
    high = np.full(10, 1.0)                     # the whole column still falling
    later = np.r_[np.zeros(7), np.full(3, 1.0)]
    frames = [(0.0, high), (2.0, later), (3.0, np.zeros(10))]
    assert rebound_share(frames, bed_top_m=0.1, mean_diameter_m=0.1, landed_s=1.0) == pytest.approx(0.3)
    assert math.isnan(rebound_share(frames, 0.1, 0.1, landed_s=5.0))


@pytest.mark.parametrize("u0", [0.0, 0.3, 3.0])
def test_landing_time_solves_the_free_fall(u0):
    """H = U0 t + g t^2 / 2 at the returned t, to rounding (the fall of the column top)."""
    h = 1.25e-3
    t = landing_time_s({"fill_height_m": h, "gravity_m_s2": G, "release_velocity_m_s": u0})
    assert u0 * t + 0.5 * G * t * t == pytest.approx(h, rel=1e-13)


def test_a_terminal_release_takes_the_recorded_drag_clock():
    record = {"release_terminal": True, "fall_time_s": 0.0308, "fill_height_m": 1e-3,
              "gravity_m_s2": G, "release_velocity_m_s": None}
    assert landing_time_s(record) == 0.0308


def test_run_share_from_snapshot_files(tmp_path):
    """20 spheres of 10 um, final bed top at 100 um: 4 centres above 110 um 1 ms after the
    landing (0.2), 2 at 2 ms; one centre at 105 um (above the top, within one diameter) is
    not counted; the frame at t = 0 (the column) is skipped."""
    n, r, dt = 20, 5e-6, 1e-8
    record = {"fill_height_m": 1e-3, "gravity_m_s2": G, "release_velocity_m_s": 3.0,
              "dt_s": dt, "z_top_all_m": 1e-4, "mean_d_um": 10.0}
    landed = landing_time_s(record)
    (tmp_path / "result.json").write_text(json.dumps(record))
    snaps = tmp_path / "snapshots"
    snaps.mkdir()

    def heights(n_up):
        z = np.full(n, 50e-6)
        z[0] = 105e-6
        z[1:1 + n_up] = 300e-6
        return z

    for k, (t, z) in enumerate([(0.0, np.full(n, 900e-6)), (landed + 1e-3, heights(4)),
                                (landed + 2e-3, heights(2))]):
        pos = np.column_stack([np.full(n, 5e-5), np.full(n, 5e-5), z])
        write_dump(snaps / f"snap_{k:03d}.dump", pos, np.full(n, r), round(t / dt), BOX)
    assert run_rebound_share(tmp_path) == pytest.approx(4 / n, abs=1e-15)
    assert math.isnan(run_rebound_share(tmp_path / "none"))
