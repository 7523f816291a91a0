"""LAMMPS input fragments shared by the two-body checks and the depositions."""
from __future__ import annotations

import dataclasses
import math

from analysis.model import parameters
from analysis.model.material import Material


@dataclasses.dataclass(frozen=True, kw_only=True)
@parameters.declare_fields(parameters.LAW)
class LawSettings:
    """Everything the pair style needs besides the material: the law parameters of
    analysis.model.parameters (the damping time A_n, s; the model set I, II, III of STUDY.md;
    the open modelling choices), with their defaults and ranges there."""

    def __post_init__(self):
        parameters.validate(self, parameters.LAW)


def pair_style_command(mat: Material, law: LawSettings) -> str:
    """``pair_style powder`` with every parameter of analysis.model.parameters spelled out
    (numbers %.17g: no rounding)."""
    values = parameters.pair_style_values(mat, law)
    return "pair_style powder " + " ".join(f"{keyword} {text}" for keyword, text in values)


def interaction_range_m(mat: Material, law: LawSettings, d_large_m: float | None = None) -> float:
    """Surface separation (m) up to which a pair interacts: D_max with the Hamaker force,
    and with classic JKR how far into tension the contact of the two largest particles
    (diameter ``d_large_m``) holds (laws/powder_law.h interaction_range, the same rule)."""
    from analysis.errors import ParameterError
    from analysis.model import adhesion_jkr

    adhesion, noncontact = parameters.aspects(law)
    reach = mat.d_max_m if noncontact == "hamaker" else 0.0
    if adhesion == "jkr" and law.jkr_hysteresis == "on":
        if d_large_m is None:
            raise ParameterError("classic JKR (adhesion='jkr'): the interaction range needs the "
                                 "largest diameter d_large_m")
        reach = max(reach, adhesion_jkr.interaction_range_m(0.25 * d_large_m, mat))
    return reach


def neighbor_skin_m(mat: Material, law: LawSettings, d_small_m: float,
                    d_large_m: float | None = None) -> float:
    """Neighbour skin: the interaction range plus a travel margin (the plugin rebuilds the
    list as soon as an atom has used up half the margin).  The margin is 10 % of the
    smallest diameter, but never less than the range itself: with D_max = 1 um and 1 um
    fines a 0.1 um margin made jkr+vdw rebuild its list almost every step (measured:
    249 builds in 300 steps, 74 % of the time in Neigh)."""
    rng = interaction_range_m(mat, law, d_large_m)
    return rng + max(0.1 * d_small_m, rng)


def size_collections(diameters_m, max_ratio: float = 2.0, max_collections: int = 4) -> list[float]:
    """Upper diameters (m) of the size collections for ``neighbor multi``: the
    diameter range split geometrically so that d_max/d_min within a collection is at
    most ``max_ratio`` (at most ``max_collections``; one collection = plain binning).

    Why: with a broad PSD a single ghost/bin cut-off is set by the largest pair
    (2 R_max + skin), so every fine particle near a boundary becomes a ghost.  With
    collections (Shire, Hanley & Stratford 2021, LAMMPS ``neighbor multi``) a fine
    particle is sent only as far as its own largest partner needs: on sample a's quick
    bed 4255 instead of 7347 ghosts (docs/performance.md)."""
    d_small, d_large = float(min(diameters_m)), float(max(diameters_m))
    n = min(max_collections, max(1, math.ceil(math.log(d_large / d_small) / math.log(max_ratio))))
    if n == 1:
        return [d_large]
    edges = [d_small * (d_large / d_small) ** ((k + 1) / n) for k in range(n)]
    edges[-1] = d_large * (1.0 + 1e-9)    # the largest particle inside the last collection
    return edges


def neighbor_commands(skin_m: float, diameters_m=None, every: int = 1, check: str = "yes") -> str:
    """Neighbour and ghost-communication settings of every powderpack run.

    ``newton off`` itself must come before the box is made (see ``HEADER``); the list of
    pair_style powder is newton-off (no reverse communication of contact history), so
    with ``newton on`` LAMMPS would only clear and reverse-communicate ghost forces that
    are always zero (43 % of the instructions of a falling sample a bed, docs/performance.md).
    Polydisperse beds use size collections (``size_collections``)."""
    edges = size_collections(diameters_m) if diameters_m is not None and len(diameters_m) else [0.0]
    if len(edges) == 1:
        return (f"neighbor {skin_m:.17g} bin\n"
                f"neigh_modify every {every} delay 0 check {check}\n"
                "comm_modify vel yes\n")
    return (f"neighbor {skin_m:.17g} multi\n"
            f"neigh_modify every {every} delay 0 check {check} collection/interval {len(edges)} "
            + " ".join(f"{e:.17g}" for e in edges) + "\n"
            "comm_modify mode multi vel yes\n")


def header(boundary: str = "p p f", atom_modify: str = "map array") -> str:
    """First lines of every powderpack input: SI, spheres, an atom map, newton off (before
    the box exists; see ``neighbor_commands``) and the box's ``boundary``."""
    return f"units si\natom_style sphere\natom_modify {atom_modify}\nnewton off\nboundary {boundary}\n"


# The header of a deposition: a periodic column on the floor, cut into subdomains across
# x and y only.  The bed ends at the bottom of a column several times taller than wide;
# LAMMPS's own grid cuts the longest side, z, and the rank holding the bed does nearly
# all the work (docs/protocol.md, "Parameter tables and batches").
HEADER = header() + "processors * * 1\n"

# The lid of the column: a specular wall at the box top (1.05 x the filled column plus
# d_max; the centre is reflected there).  Without it a particle thrown up out of the bed
# is lost and the run dies ("Lost atoms").  Particles do get thrown that high: a quick
# h jkr bed has particles at up to 0.43 m/s, 2.6 times the fastest free-fall speed of the
# column (docs/notes; the snap-in energy of analysis.model.collision.snap_in_energy, x34 at
# Y/200 with the adhesion kept, is enough for that).
# Above the lid such a particle would fly on and come back down through it at the speed
# it went up with; the lid sends it back sooner with that speed (to g dt |v| per
# reflection, tests/powderpack/test_lammps_input.py).
LID = "fix lid all wall/reflect zhi EDGE"
