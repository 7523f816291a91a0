"""yade_scripts/collision.py: two spheres and a sphere on the floor in YADE against our
physics (skipped when YADE is not installed)."""
from __future__ import annotations

import math

import pytest

from analysis.model.material import GLASS
from tests.helpers.yade import SCRIPTS, needs_yade, result_line, yade


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
@pytest.mark.parametrize("d_um,v", [(10.0, 1.0), (50.0, 0.1)])
def test_yade_head_on_restitution_and_stiffness(d_um, v):
    """Two spheres head-on in YADE (our scene, our betan): e within 1 % of our default 0.9
    at the reference impact (10 um, 1 m/s) and, YADE's damping being speed- and
    size-independent, at 50 um, 0.1 m/s too.  kno and kso are our rho_el (Eq. 4) and our
    tangential coefficient 4G/(2 - nu) sqrt(R_eff) (Eq. 5), to rounding."""
    r = result_line(yade(SCRIPTS / "collision.py", "pair", d_um, v))
    assert r["e"] == pytest.approx(0.9, rel=0.01)
    y, nu = r["youngs_pa"], GLASS.poisson
    reff = 0.25 * d_um * 1e-6
    assert r["kno"] == pytest.approx(2 * y / (3 * (1 - nu ** 2)) * math.sqrt(reff), rel=1e-9)
    assert r["kso"] == pytest.approx(4 * y / (2 * (1 + nu)) / (2 - nu) * math.sqrt(reff), rel=1e-9)


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
def test_yade_floor_restitution_and_static_overlap():
    """The floor box: a 10 um sphere hitting it at 1 m/s rebounds with e within 1 % of
    0.9, and a 50 um sphere at rest on it overlaps by our floor's Hertz overlap
    (m g / rho_el(R))^(2/3) to 1 % -- i.e. the floor's raised E compensates YADE's R/2."""
    r = result_line(yade(SCRIPTS / "collision.py", "floor", 10, 1.0))
    assert r["e"] == pytest.approx(0.9, rel=0.01)
    r = result_line(yade(SCRIPTS / "collision.py", "rest", 50))
    assert r["overlap_m"] == pytest.approx(r["overlap_ours_m"], rel=0.01)


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
def test_yade_floor_holds_across_the_period():
    """Spheres sliding (friction 0) across the periodic x and y boundaries and the seams
    of the 3 x 3 floor boxes stay on the floor at z = R minus their weight overlap
    (within 1e-3 R), with contacts along z (see ppyade.build_scene for the floors YADE's
    periodic collider does not handle)."""
    r = result_line(yade(SCRIPTS / "collision.py", "slide", 20, 0.5))
    assert r["periods_travelled"] > 1.0
    assert r["radius_m"] * (1 - 1e-3) < r["z_min_m"] <= r["z_max_m"] < r["radius_m"] * (1 + 1e-3)
    assert r["floor_contacts_along_z"]
