"""The relaxation criteria of analysis.sample.relaxation (NumPy only; LAMMPS and YADE
depositions use them)."""
from __future__ import annotations

import numpy as np

from analysis.sample import relaxation
from powderpack.deposit import PRESETS


def test_kinetic_energy_leaves_the_rattlers_out():
    """E = m v^2 / 2 + m r^2 w^2 / 5 per sphere; the bulk sum drops the n most energetic,
    and is 0 when all are dropped; the criterion counts consecutive checks after T_fall."""
    v = np.array([[1.0, 0, 0], [0, 2.0, 0], [0, 0, 3.0]])
    w = np.array([[0, 0, 10.0], [0, 0, 0], [0, 0, 0]])
    r, m = np.full(3, 0.1), np.array([1.0, 2.0, 0.5])
    per = relaxation.kinetic_energies(v, w, r, m)
    np.testing.assert_allclose(per, [0.5 + 0.2 * 0.01 * 100, 4.0, 2.25])
    assert relaxation.bulk_kinetic_energy(per, 1) == per[0] + per[2]
    assert relaxation.bulk_kinetic_energy(per, 3) == 0.0
    assert relaxation.n_rattlers(0.01, 250) == 3 and relaxation.n_rattlers(0.01, 10) == 1
    assert relaxation.checks_below(2, 1.1, 1.0, 1e-9, 1e-8) == 3
    assert relaxation.checks_below(2, 0.9, 1.0, 1e-9, 1e-8) == 0    # before the fall time
    assert relaxation.checks_below(2, 1.1, 1.0, 1e-7, 1e-8) == 0


def test_frozen_packing_compares_rows_measured_in_the_bed_frame():
    """Rows [t, phi, z_max, ke, ke_bulk, bed_lift]: three within 1e-3 in Phi and z_max
    (relative) freeze the packing; rows without the bed_lift column were measured from
    the floor and are not compared with the bed-frame ones."""
    tol = PRESETS["quick"].frozen_tolerance
    rows = [[t, 0.2342 + 1e-4 * k, 59.49e-6, 1e-16, 1e-16, 5e-7] for k, t in enumerate((1, 2, 3))]
    assert relaxation.packing_frozen(rows, tol)
    assert not relaxation.packing_frozen([r[:5] for r in rows[:1]] + rows[1:], tol)
    moved = [r.copy() for r in rows]
    moved[2][2] *= 1.002    # z_max up 0.2 %
    assert not relaxation.packing_frozen(moved, tol)
    assert not relaxation.packing_frozen(rows[:2], tol)


def test_frozen_contacts_allow_a_hopping_cake():
    """Rows [t, n_contacts, n_changed] every half fall time: a network of 2585 contacts
    (sample a at Y*0.01) that changes by at most 1e-3 of them (2) over each of the last two
    half falls is frozen, whatever Phi does; 3 changes, an unknown count (-1, the first
    row after a resume from an older checkpoint) or no contacts at all are not."""
    tol = PRESETS["quick"].frozen_tolerance
    rows = [[1.0, 2568, 14], [1.5, 2585, 2], [2.0, 2585, 0]]
    assert relaxation.contacts_frozen(rows, tol)
    assert not relaxation.contacts_frozen(rows[:1], tol)
    assert not relaxation.contacts_frozen(rows[:2], tol)    # 14 changes in the first half
    assert not relaxation.contacts_frozen(rows[:2] + [[2.0, 2585, 3]], tol)
    assert not relaxation.contacts_frozen([rows[0], [1.5, 2585, -1], rows[2]], tol)
    assert not relaxation.contacts_frozen([[1.5, 0, 0], [2.0, 0, 0]], tol)


def test_relaxation_needs_numpy_only():
    """YADE's Python imports analysis.sample.relaxation: it must not pull in SciPy, LAMMPS or
    powderpack (the import graph, checked in a fresh interpreter)."""
    import subprocess
    import sys

    code = ("import sys, analysis.sample.relaxation, analysis.atomic_write; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('scipy', 'lammps', 'powderpack', 'matplotlib')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
