"""The frozen regression: a small bed under each model set (and under classic JKR and DMT
with the pull-off cap), rerun from its committed input (tests/regression/make_frozen.py),
must end in the committed state bit for bit: every
position, velocity, force, angular velocity and torque the same double.  Any change of the
law's arithmetic, of the order in which forces are summed or of what the contact histories
carry through a restart shows here."""
from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.model.material import Material
from powderpack.lammps_input import LawSettings, pair_style_command
from tests.regression import make_frozen as frozen

pytestmark = [pytest.mark.usefixtures("plugin"), pytest.mark.lammps]

META = json.loads((frozen.DATA_DIR / "meta.json").read_text())


def _assert_bit_equal(state: dict, model: str):
    saved = np.load(frozen.DATA_DIR / f"final_{frozen.file_stem(model)}.npz")
    for name in frozen.STATE:
        got, want = state[name], saved[name]
        assert got.shape == want.shape == (META["particles"], 3), name
        differ = got.view(np.uint64) != want.view(np.uint64)
        assert not differ.any(), (f"{model}: {name} differs in {int(differ.sum())} of {got.size} "
                                  f"values, largest by {np.max(np.abs(got - want)):.3g}")


def _run(model: str, tmp_path, pair_style=None) -> dict:
    text = (frozen.DATA_DIR / f"input_{frozen.file_stem(model)}.lammps").read_text()
    return frozen.run(text, frozen.DATA_DIR / "particles.data", tmp_path / "half.restart", pair_style)


@pytest.mark.parametrize("model", frozen.CONFIGS)
def test_committed_input_ends_in_the_committed_state(model, tmp_path):
    """The run exercises the floor and (with adhesion) contacts held in tension, as recorded
    when it was frozen, and reproduces the committed end state exactly (through a restart
    file: classic JKR's touching flags included)."""
    record = META["models"][model]
    assert record["floor_contacts"] > 0 and record["touching_pairs"] > 20
    if model != "none":
        assert record["pairs_in_tension"] > 0
    state = _run(model, tmp_path)
    assert state["floor_contacts"] == record["floor_contacts"]
    _assert_bit_equal(state, model)


@pytest.mark.parametrize("model", frozen.CONFIGS)
def test_pair_style_written_by_lammps_input_gives_the_same_bits(model, tmp_path):
    """The pair_style command that powderpack.lammps_input writes for the frozen
    material and law (the model alias and every keyword it spells out) gives the same
    end state."""
    record = META["models"][model]
    command = pair_style_command(Material(**record["material"]), LawSettings(**record["law"]))
    _assert_bit_equal(_run(model, tmp_path, pair_style=command), model)
