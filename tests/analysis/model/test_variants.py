"""Named model variants (analysis.model.variants): each a valid, distinct reading of the
open switches; a run takes the variant's switches unless an option says otherwise, and
records the variant its switches match."""
from __future__ import annotations

import subprocess
import sys

import pytest

from analysis.errors import ParameterError
from analysis.model.parameters import PARAMETERS
from analysis.model.variants import (DEFAULT_VARIANT, VARIANT_SWITCHES, VARIANTS, Variant,
                                     matching_variant, resolve_switches, variant)
from powderpack.deposit.checkpoint import config_from_json, config_to_json
from powderpack.deposit.setup import RunConfig


def test_every_variant_sets_every_switch_to_an_allowed_value():
    assert DEFAULT_VARIANT in VARIANTS
    for v in VARIANTS.values():
        switches = v.switches()
        assert tuple(switches) == VARIANT_SWITCHES
        for name, value in switches.items():
            assert value in PARAMETERS[name].choices, (v.name, name, value)


def test_variants_are_distinct_and_recognised_from_their_switches():
    """No two variants share a reading, so the variant a run records is unambiguous."""
    readings = {tuple(v.switches().items()) for v in VARIANTS.values()}
    assert len(readings) == len(VARIANTS)
    for name, v in VARIANTS.items():
        assert matching_variant(v.switches()) == name
    other = dict(VARIANTS[DEFAULT_VARIANT].switches(), tension_damping="clip")
    assert matching_variant(other) is None


def test_the_two_readings_of_the_coulomb_cap():
    """thornton caps Eq. 5 with the viscoelastic force, liggghts with the net normal force."""
    assert variant("thornton").switches()["friction_normal"] == "ve"
    assert variant("liggghts").switches()["friction_normal"] == "total"


def test_explicit_switches_override_the_variant():
    got = resolve_switches("liggghts", {"friction_normal": None, "vdw_contact": "off"})
    assert got["friction_normal"] == "total" and got["vdw_contact"] == "off"
    cfg = RunConfig(variant="liggghts", friction_normal="ve")
    assert cfg.friction_normal == "ve" and matching_variant(cfg.switches()) == "thornton"


def test_unknown_variant_and_bad_variant_switch_are_named():
    with pytest.raises(ParameterError, match="variant='paper' is unknown"):
        RunConfig(variant="paper")
    with pytest.raises(ParameterError, match="'model' is not a switch a variant sets"):
        Variant("x", {"model": "jkr"}, "")
    with pytest.raises(ParameterError, match="friction_normal='half'"):
        Variant("x", {"friction_normal": "half"}, "")


def test_a_checkpoint_keeps_its_switches_whatever_the_default_variant():
    """A checkpoint stores the resolved switches, so a resumed run keeps its reading even
    when it was written without a variant (or the default variant changes)."""
    d = config_to_json(RunConfig(variant="liggghts"))
    d.pop("variant")
    assert config_from_json(d).friction_normal == "total"


def test_cli_refuses_an_unknown_variant_with_exit_2(tmp_path):
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "run", "--sample", "i",
                          "--variant", "bogus", "--out", str(tmp_path / "r")],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "bogus" in res.stderr
    assert not (tmp_path / "r").exists()
    table = tmp_path / "t.csv"
    table.write_text("name,sample,variant\nok,i,thornton\nbad,i,bogus\n")
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--dry-run",
                          "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "bogus" in res.stderr and "variant" in res.stderr
