"""Named model variants: each a fixed reading of the law's open switches (docs/model.md,
"Model variants").  A variant sets the switches it names; every other switch keeps the
law's default of analysis.model.parameters.  `--variant` on the commands and the
``variant`` column of a table pick one, an explicit switch option overrides it, and
result.json records which variant the run's switches match (None: none of them).
Pure data, no NumPy."""
from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import Mapping

from analysis.errors import ParameterError
from analysis.model.parameters import PARAMETERS, SWITCHES, check

# the switches a variant fixes; the model (set I, II, III) is what a study varies, so no
# variant sets it
VARIANT_SWITCHES = tuple(s.name for s in SWITCHES if s.name != "model")


@dataclasses.dataclass(frozen=True)
class Variant:
    """One reading of the open choices: ``changes`` maps switch names to values that
    differ from the law's defaults; ``doc`` says what it stands for and why."""

    name: str
    changes: Mapping[str, str]
    doc: str

    def __post_init__(self):
        for switch, value in self.changes.items():
            if switch not in VARIANT_SWITCHES:
                raise ParameterError(f"variant {self.name!r}: {switch!r} is not a switch a "
                                     f"variant sets (choose from {', '.join(VARIANT_SWITCHES)})")
            check(switch, value)
        object.__setattr__(self, "changes", MappingProxyType(dict(self.changes)))

    def switches(self) -> dict[str, str]:
        """Every switch a variant sets, with this variant's value."""
        return {name: self.changes.get(name, PARAMETERS[name].default) for name in VARIANT_SWITCHES}


VARIANTS = {v.name: v for v in (
    Variant("thornton", {"friction_normal": "ve"},
            "Eq. 5 capped by the viscoelastic force of Eq. 2: an adhered contact at rest "
            "holds about mu times its adhesion in shear (Thornton 1991; LAMMPS "
            "granular jkr caps with mu |F_ne + 2 F_pulloff|)"),
    Variant("liggghts", {"friction_normal": "total"},
            "Eq. 5 capped by the net normal force, adhesion included: the convention of "
            "LIGGGHTS, the paper's code base (its cohesion models default to "
            "tangential_reduce off, so the Coulomb cap sees the cohesion force)"),
)}

DEFAULT_VARIANT = "thornton"


def variant(name: str) -> Variant:
    """The variant called ``name``; ParameterError naming it if there is none."""
    if name not in VARIANTS:
        raise ParameterError(f"variant={name!r} is unknown (choose from {', '.join(VARIANTS)})")
    return VARIANTS[name]


def resolve_switches(name: str, given: Mapping[str, str | None]) -> dict[str, str]:
    """The switches of a run: variant ``name``'s, replaced by the ``given`` values that are
    not None (explicit options or table columns)."""
    values = variant(name).switches()
    values.update({k: v for k, v in given.items() if k in values and v is not None})
    return values


def matching_variant(switches: Mapping[str, str]) -> str | None:
    """The name of the variant whose switches all equal ``switches`` (None: no variant)."""
    for v in VARIANTS.values():
        if all(switches.get(k) == value for k, value in v.switches().items()):
            return v.name
    return None
