"""A deposition run (powderpack.deposit.run): a small one relaxes and packs in a sane range;
a blow-up stops the run and keeps the failed state."""
from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model.variants import DEFAULT_VARIANT, VARIANTS
from analysis.sample import packing
from powderpack import deposit
from tests.helpers.deposition import small_config


@pytest.mark.lammps
@pytest.mark.slow
def test_small_deposition_relaxes(tmp_path):
    """A <= 300-particle jkr+vdw deposition (Y/10^4 to keep it short) relaxes within its
    time limit and packs in a physically sane range (between the loosest cohesive packings
    and random close packing: 0.25 < Phi < 0.66); every particle stays in the box."""
    r = deposit.run(small_config(stiffness_scale=1e-4), tmp_path / "run", progress=False)
    assert r["relaxed"] is True
    assert r["n_particles"] <= 300
    assert 0.25 < r["phi_mean"] < 0.66
    assert abs(r["phi_exact_mean"] - r["phi_mean"]) < 0.1
    assert r["relaxed_by"] in ("kinetic energy", "frozen packing")
    if r["relaxed_by"] == "kinetic energy":
        assert r["ke_bulk_final_j"] < r["ke_target_j"]
    else:    # Phi and z_max did not move over the last fall time
        hist = json.loads(r["phi_history"])
        assert np.ptp([h[1] for h in hist[-3:]]) < 1e-3
    for f in ("result.json", "final.dump", "final.vtk", "log.lammps", "particles.data"):
        assert (tmp_path / "run" / f).exists()
    # the run records its switches and the named variant they match
    assert r["variant"] == DEFAULT_VARIANT
    assert {k: r[k] for k in VARIANTS[DEFAULT_VARIANT].switches()} == VARIANTS[DEFAULT_VARIANT].switches()
    # the Mindlin springs' ledger is recorded at every half fall time (rows t, gained by
    # pair and floor contacts, held now, removed by sliding); the springs of a bed at rest
    # hold k_t zeta^2/2 > 0, sliding only removes energy, and the net work is the balance
    springs = np.array(json.loads(r["spring_energy_history"]))
    assert springs.shape == (len(json.loads(r["phi_history"])), 5)
    assert springs[-1, 3] > 0 and r["spring_slide_loss_j"] >= 0 and np.all(np.isfinite(springs))
    assert r["spring_net_work_j"] == pytest.approx(
        r["spring_stiffening_energy_j"] + r["spring_stiffening_energy_floor_j"]
        - r["spring_energy_held_j"] - r["spring_slide_loss_j"], rel=1e-12)
    if r["relaxed_by"] != "kinetic energy":    # it ended right after that row
        assert r["spring_stiffening_energy_j"] == springs[-1, 1]
    # Eq. 11 re-measured from the dump (the bed: particles in flight left out) equals the
    # run's own number; an adhesive bed at rest has none in flight
    again = packing.phi_of_dump(tmp_path / "run" / "final.dump")
    assert again["eq11"]["phi_mean"] == pytest.approx(r["phi_mean"], rel=1e-9)
    assert r["n_airborne"] == again["n_airborne"] == 0
    # a finished run is never overwritten
    with pytest.raises(ParameterError, match="exists"):
        deposit.run(small_config(stiffness_scale=1e-4), tmp_path / "run", progress=False)


@pytest.mark.lammps
def test_blow_up_stops_and_keeps_the_failed_state(tmp_path):
    """A forced step 40x above Eq. 13 makes contacts explode: the run stops with an error
    (runaway kinetic energy or lost atoms), writes no result.json, and leaves
    failure.dump with positions, velocities and spins of the failed state."""
    s = deposit.prepare(small_config(capture_check=False, model="none", stiffness_scale=1e-4))
    cfg = small_config(capture_check=False, model="none", stiffness_scale=1e-4,
                 dt_s=40 * s.dt_eq13_s, force_dt=True)
    with pytest.raises(Exception, match="(?i)kinetic energy|lost atoms|nan"):
        deposit.run(cfg, tmp_path / "boom", progress=False)
    assert not (tmp_path / "boom" / "result.json").exists()
    dump = (tmp_path / "boom" / "failure.dump").read_text().splitlines()
    assert dump[8].split()[2:] == ["id", "type", "radius", "x", "y", "z", "vx", "vy", "vz",
                                   "omegax", "omegay", "omegaz"]
    # a second failure in the same folder (a resumed run) keeps the first dump
    first = (tmp_path / "boom" / "failure.dump").read_bytes()
    with pytest.raises(Exception, match="(?i)kinetic energy|lost atoms|nan"):
        deposit.run(cfg, tmp_path / "boom", progress=False)
    assert (tmp_path / "boom" / "failure.dump").read_bytes() == first
    assert len(list((tmp_path / "boom").glob("failure_step*.dump"))) == 1
