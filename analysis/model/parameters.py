"""The parameters and switches of the force law, each declared once.

Every entry of PARAMETERS holds the name (the ``pair_style powder`` keyword, and with
dashes the command-line option and batch column), the Python attribute, the symbol of the
material tables (data/glass.csv), the unit, the default, the allowed range or choices and a
one-line description.  From this table come the fields, defaults and validation of
analysis.model.material.Material and powderpack.lammps_input.LawSettings, the ``pair_style``
command, the command-line options of the switches and the order of the C ABI's parameter
vector (laws/capi/powder_law_capi.cpp).  The C++ law declares its own table
(laws/powder_parameters.h), which tests/laws/test_powder_parameters.py holds equal to this
one.

SI units throughout.
"""
from __future__ import annotations

import dataclasses
import math

from analysis.errors import ParameterError, plain

MATERIAL = "material"    # a field of analysis.model.material.Material
LAW = "law"              # a field of powderpack.lammps_input.LawSettings


def _bound_text(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


@dataclasses.dataclass(frozen=True)
class Range:
    """Allowed values of a number: finite, above ``low`` (or equal to it when
    ``low_inclusive``), below ``high``, and above the parameter named ``above``."""

    low: float
    low_inclusive: bool = False
    high: float = math.inf
    above: str | None = None

    def contains(self, value: float, above_value: float | None = None) -> bool:
        beyond_low = value >= self.low if self.low_inclusive else value > self.low
        return bool(math.isfinite(value) and beyond_low and value < self.high
                    and (above_value is None or value > above_value))

    def text(self, above_label: str = "") -> str:
        """'must be > 0', 'must lie in (0, 0.5)', 'must exceed d_min_m=1.65e-10'."""
        if self.above is not None:
            return f"must exceed {above_label}"
        if math.isfinite(self.high):
            return f"must lie in {'[' if self.low_inclusive else '('}{_bound_text(self.low)}, " \
                   f"{_bound_text(self.high)})"
        return f"must be {'>=' if self.low_inclusive else '>'} {_bound_text(self.low)}"


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One law parameter (a number with a ``range``) or switch (a name from ``choices``,
    in the order of the C++ enum)."""

    name: str
    attribute: str
    symbol: str
    unit: str
    default: float | str
    doc: str
    owner: str = MATERIAL
    range: Range | None = None
    choices: tuple[str, ...] = ()
    in_pair_style: bool = True
    optional: bool = False    # a material table may leave it out: then its default

    @property
    def is_switch(self) -> bool:
        return bool(self.choices)

    @property
    def option(self) -> str:
        """The command-line option without its dashes, and the batch column."""
        return self.name.replace("_", "-")

    def text(self, value) -> str:
        """The value as the pair_style command spells it (numbers %.17g: no rounding)."""
        return value if self.is_switch else f"{float(value):.17g}"

    def abi_number(self, value) -> float:
        """The value in the C ABI's vector: a number itself, a switch its choice's index."""
        return float(self.choices.index(value)) if self.is_switch else float(value)


def _number(name, attribute, symbol, unit, default, doc, range_, **kw) -> Parameter:
    return Parameter(name, attribute, symbol, unit, default, doc, range=range_, **kw)


def _switch(name, default, choices, doc) -> Parameter:
    return Parameter(name, name, "", "", default, doc, owner=LAW, choices=choices)


POSITIVE = Range(0.0)
NON_NEGATIVE = Range(0.0, low_inclusive=True)

# the order is the C ABI's (pair-style entries) and that of Material's fields
PARAMETERS = {p.name: p for p in (
    _number("density", "density_kg_m3", "rho_p", "kg/m^3", 2500.0, "particle material density",
            POSITIVE, in_pair_style=False),
    _number("youngs", "youngs_pa", "Y", "Pa", 63e9, "Young's modulus", POSITIVE),
    _number("poisson", "poisson", "nu", "1", 0.24, "Poisson's ratio", Range(0.0, high=0.5)),
    _number("friction", "friction", "mu", "1", 0.5, "Coulomb friction coefficient (Eq. 5)",
            NON_NEGATIVE),
    _number("surface_energy", "surface_energy_j_m2", "gamma", "J/m^2", 0.05,
            "surface energy density of JKR (Eq. 6)", NON_NEGATIVE),
    _number("hamaker", "hamaker_j", "A_H", "J", 1.0e-19,
            "Hamaker constant (Eq. 10: A_H = 24 pi D_min^2 gamma)", NON_NEGATIVE),
    _number("dmin", "d_min_m", "D_min", "m", 1.65e-10,
            "minimal surface distance at contact, where the Hamaker force is clamped", POSITIVE),
    _number("dmax", "d_max_m", "D_max", "m", 1.0e-6, "van der Waals cut-off distance",
            Range(0.0, above="dmin")),
    _number("gravity", "gravity_m_s2", "g", "m/s^2", 9.81, "gravitational acceleration",
            NON_NEGATIVE, in_pair_style=False),
    _number("damping_time", "damping_time_s", "A_n", "s", 0.0,
            "damping time of Eq. 2 (set from the coefficient of restitution)", NON_NEGATIVE,
            owner=LAW),
    _switch("model", "jkr+vdw", ("none", "jkr", "jkr+vdw"),
            "force model set: none (I), jkr (II), jkr+vdw (III); an alias of the adhesion and "
            "noncontact aspects, where those are from-model"),
    _switch("adhesion", "from-model", ("from-model", "jkr-paper", "jkr", "dmt", "none"),
            "contact adhesion: from-model (the model set's), jkr-paper (Eqs. 6-9, additive), jkr "
            "(classic JKR, total force with hysteresis), dmt (Hertz - 4 pi gamma R), none"),
    _switch("noncontact", "from-model", ("from-model", "hamaker", "none"),
            "non-contact attraction: from-model (the model set's), hamaker (item 4, Eq. 10), none"),
    _switch("jkr_hysteresis", "on", ("on", "off"),
            "classic JKR (adhesion jkr): on = the contact holds into tension down to the pull-off "
            "distance; off = only while the surfaces overlap"),
    _switch("tension_damping", "allow", ("allow", "clip"),
            "allow: Eq. 2 as written; clip: viscoelastic force never attractive"),
    _switch("friction_normal", "ve", ("ve", "total", "pulloff"),
            "F_n capping friction (Eq. 5): ve = Eq. 2 force, total = with adhesion, pulloff = "
            "|F_ne + 2 F_po| (force without damping plus twice the pull-off force)"),
    _switch("tangential_form", "displacement", ("displacement", "incremental"),
            "history of Eq. 5: displacement (zeta, as written) or incremental (the elastic "
            "force, scaled with k_t on unloading)"),
    _switch("vdw_contact", "on", ("on", "off"),
            "on: Hamaker force also between touching particles (clamped at D_min); off: across "
            "a gap only"),
    # rolling resistance (analysis/model/rolling_sds.py, laws/rolling_sds.h)
    _switch("rolling", "none", ("none", "sds"),
            "rolling resistance: none, or sds (spring-dashpot-slider, LAMMPS rolling sds; "
            "needs friction > 0)"),
    _number("rolling_friction", "rolling_friction", "mu_r", "1", 0.0,
            "rolling-resistance coefficient mu_r: the rolling force is capped at mu_r |F_n|",
            NON_NEGATIVE, optional=True),
    _number("rolling_stiffness", "rolling_stiffness", "kappa_r", "1", 1.0,
            "rolling spring k_r = kappa_r k_t (k_t of Eq. 5 at the contact)", POSITIVE,
            optional=True),
    _number("rolling_damping", "rolling_damping", "eta_r", "1", 1.0,
            "rolling dashpot gamma_r = eta_r A_t sqrt(R xi) (the dashpot of Eq. 5)",
            NON_NEGATIVE, optional=True),
)}

PAIR_STYLE = tuple(p for p in PARAMETERS.values() if p.in_pair_style)
# the aspects the model set stands for: (adhesion, noncontact) of each
MODEL_ASPECTS = {"none": ("none", "none"), "jkr": ("jkr-paper", "none"),
                 "jkr+vdw": ("jkr-paper", "hamaker")}
FROM_MODEL = "from-model"
SWITCHES = tuple(p for p in PARAMETERS.values() if p.is_switch)
MODELS = PARAMETERS["model"].choices


def of(owner: str) -> tuple[Parameter, ...]:
    return tuple(p for p in PARAMETERS.values() if p.owner == owner)


def material_by_symbol() -> dict[str, Parameter]:
    """The material parameters by their symbol in a material table (data/glass.csv)."""
    return {p.symbol: p for p in of(MATERIAL)}


def check(name: str, value, record=None):
    """``value`` if parameter ``name`` allows it, else ParameterError naming it.  A range
    relative to another parameter (D_max > D_min) reads that one from ``record``."""
    p = PARAMETERS[name]
    if p.is_switch:
        if value not in p.choices:
            raise ParameterError(f"parameter {p.attribute}={value!r} is unknown "
                                 f"(choose from {', '.join(p.choices)})")
        return value
    other = PARAMETERS[p.range.above] if p.range.above else None
    above_value = getattr(record, other.attribute) if other else None
    if not p.range.contains(value, above_value):
        label = f"{other.attribute}={plain(above_value)!r}" if other else ""
        raise ParameterError(f"parameter {p.attribute}={plain(value)!r} {p.range.text(label)}")
    return value


def aspects(law) -> tuple[str, str]:
    """(adhesion, noncontact) of a law record: its explicit choices, else its model's."""
    from_model = MODEL_ASPECTS[law.model]
    return tuple(from_model[k] if value == FROM_MODEL else value
                 for k, value in enumerate((law.adhesion, law.noncontact)))


def check_combination(law) -> None:
    """ParameterError naming a combination of switches that makes no sense: vdw_contact
    says where the Hamaker force acts, so it needs one; jkr_hysteresis is classic JKR's."""
    adhesion, noncontact = aspects(law)
    if law.vdw_contact == "off" and noncontact != "hamaker":
        raise ParameterError(f"vdw_contact='off' needs the Hamaker force (noncontact='hamaker' or "
                             f"model='jkr+vdw'), not model={law.model!r} noncontact={law.noncontact!r}")
    if law.jkr_hysteresis == "off" and adhesion != "jkr":
        raise ParameterError(f"jkr_hysteresis='off' is a setting of classic JKR (adhesion='jkr'), "
                             f"not of adhesion={adhesion!r}")


def check_pairing(material, law) -> None:
    """ParameterError naming a law that makes no sense with the material: rolling
    resistance acts through a contact that grips, so rolling sds needs friction > 0."""
    if law.rolling == "sds" and material.friction == 0.0:
        raise ParameterError(f"rolling='sds' needs friction > 0, not friction={plain(material.friction)!r} "
                             "(a contact that cannot grip cannot resist rolling)")


def validate(record, owner: str) -> None:
    """ParameterError naming the first of ``record``'s parameters outside its range, or a
    combination of the law's switches that makes no sense."""
    for p in of(owner):
        check(p.name, getattr(record, p.attribute), record)
    if owner == LAW:
        check_combination(record)


def declare_fields(owner: str):
    """Class decorator, applied before ``dataclasses.dataclass``: the owner's parameters
    become the fields of the class, in table order, with their defaults."""
    def add_fields(cls):
        annotations = {}
        for p in of(owner):
            annotations[p.attribute] = type(p.default)
            setattr(cls, p.attribute, dataclasses.field(default=p.default, metadata={"parameter": p}))
        cls.__annotations__ = {**annotations, **cls.__dict__.get("__annotations__", {})}
        return cls
    return add_fields


def pair_style_values(material, law) -> list[tuple[str, str]]:
    """(keyword, text) of every pair-style parameter, in table order; ParameterError if
    the law makes no sense with the material (check_pairing)."""
    check_pairing(material, law)
    records = {MATERIAL: material, LAW: law}
    return [(p.name, p.text(getattr(records[p.owner], p.attribute))) for p in PAIR_STYLE]


def abi_vector(material, law) -> list[float]:
    """The C ABI's parameter vector (laws/capi/powder_law_capi.cpp): the pair-style
    parameters in table order, a switch as the index of its choice."""
    check_pairing(material, law)
    records = {MATERIAL: material, LAW: law}
    return [p.abi_number(getattr(records[p.owner], p.attribute)) for p in PAIR_STYLE]
