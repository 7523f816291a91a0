"""Two-body properties of the force law: restitution, equilibrium, pull-off.

* :func:`head_on_restitution` integrates the model's own head-on collision (Eq. 2 only,
  no adhesion) and returns the coefficient of normal restitution e.
* :func:`damping_time_from_restitution` inverts it: the damping time A_n of Eq. 2 that
  gives a chosen e for a reference pair (STUDY.md item 1: "numerical inversion of the
  model's own two-body collision is exact").
* :func:`equilibrium_overlap` and :func:`pulloff_force` give the static adhesive contact
  of model sets II and III.

Default restitution (a documented choice, the paper does not state e)
----------------------------------------------------------------------
e = :data:`DEFAULT_RESTITUTION` = 0.9 for a head-on collision of two equal glass spheres
of diameter :data:`REFERENCE_DIAMETER_M` = 10 um at :data:`REFERENCE_VELOCITY_M_S` =
1 m/s.  In the Brilliantov model e depends on the velocity and size (it falls with v and
rises with R), so A_n (a material constant) is fixed at this reference point.

Dimensionless collision
-----------------------
With xi = xi0 x, t = (xi0 / v) s and xi0 = (M_eff v^2 / rho_el)^(2/5), Eq. 2 in
M_eff xi'' = -F_n becomes

    x'' = -sqrt(x) (x + beta x'),     x(0) = 0, x'(0) = 1,

with the single damping number beta = (3/2) A_n v / xi0 = (3/2) A_n v^(1/5)
(rho_el / M_eff)^(2/5).  e = |x'| at separation is a function of beta (and of the
``tension_damping`` mode) only; it is computed once per beta and cached.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from analysis.errors import ParameterError, plain
from analysis.model import adhesion_jkr, forces
from analysis.model.material import GLASS, Material
from analysis.model.parameters import aspects, check

__all__ = [
    "DEFAULT_RESTITUTION",
    "REFERENCE_VELOCITY_M_S",
    "REFERENCE_DIAMETER_M",
    "CollisionResult",
    "overlap_scale",
    "damping_number",
    "head_on_collision",
    "head_on_restitution",
    "damping_time_from_restitution",
    "default_damping_time",
    "equilibrium_overlap",
    "pulloff_force",
    "snap_in_energy",
]

#: Default coefficient of normal restitution (documented choice; the paper gives none).
DEFAULT_RESTITUTION = 0.9
#: Impact velocity at which DEFAULT_RESTITUTION holds, m/s.
REFERENCE_VELOCITY_M_S = 1.0
#: Diameter of the two equal spheres for which DEFAULT_RESTITUTION holds, m.
REFERENCE_DIAMETER_M = 10e-6

_RTOL = 1e-11
_ATOL = 1e-13
#: Largest damping number searched when inverting e (e ~ 2e-12 there for "allow").
_BETA_MAX = 300.0


@dataclasses.dataclass(frozen=True)
class CollisionResult:
    """Outcome of a head-on viscoelastic collision.

    Attributes
    ----------
    restitution : float
        e = |v_out| / v_in (0 if the pair does not separate).
    contact_time_s : float
        Duration of the repulsive contact, s (to xi = 0, or to F_n = 0 for "clip").
    max_overlap_m : float
        Largest overlap reached, m.
    damping_number : float
        beta = (3/2) A_n v / xi0 (see module docstring).
    """

    restitution: float
    contact_time_s: float
    max_overlap_m: float
    damping_number: float


# ---------------------------------------------------------------------------
# scales
# ---------------------------------------------------------------------------
def _pair(r1_m, r2_m, mat):
    r1 = float(forces.validate_radius("r1_m", r1_m))
    r2 = float(forces.validate_radius("r2_m", r2_m))
    r_eff = r1 * r2 / (r1 + r2)
    m1 = float(forces.sphere_mass(r1, mat))
    m2 = float(forces.sphere_mass(r2, mat))
    return r_eff, m1 * m2 / (m1 + m2)


def _check_velocity(v):
    v = float(v)
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"parameter impact_velocity_m_s={plain(v)!r} must be finite and > 0")
    return v


def overlap_scale(m_eff_kg, r_eff_m, mat: Material, impact_velocity_m_s):
    """Overlap scale xi0 = (M_eff v^2 / rho_el)^(2/5), m (rho_el of Eq. 4).

    The undamped Hertz collision reaches xi_max = (5/4)^(2/5) xi0.
    """
    rho = forces.hertz_coefficient(r_eff_m, mat)
    return (m_eff_kg * impact_velocity_m_s**2 / rho) ** 0.4


def damping_number(damping_time_s, m_eff_kg, r_eff_m, mat: Material, impact_velocity_m_s):
    """Dimensionless damping beta = (3/2) A_n v / xi0 of the head-on collision (Eq. 2)."""
    xi0 = overlap_scale(m_eff_kg, r_eff_m, mat, impact_velocity_m_s)
    return 1.5 * damping_time_s * impact_velocity_m_s / xi0


# ---------------------------------------------------------------------------
# dimensionless collision x'' = -sqrt(x)(x + beta x')
# ---------------------------------------------------------------------------
@functools.lru_cache(maxsize=4096)
def _collision(beta: float, clip: bool):
    """Return (e, contact time, max overlap) in units of v, xi0/v, xi0."""
    if beta < 0 or not math.isfinite(beta):
        raise ParameterError(f"damping number beta={plain(beta)!r} must be finite and >= 0")

    def rhs(_t, y):
        x, w = y
        sq = math.sqrt(x) if x > 0.0 else 0.0
        f = sq * (x + beta * w)                      # Eq. 2, scaled
        if clip and f < 0.0:
            f = 0.0
        return (w, -f)

    # Start from the series solution x = s - (4/15) b s^(5/2) - (4/35) s^(7/2)
    # + (b^2/15) s^4 + ..., which avoids the sqrt(x) singularity of the Jacobian at x = 0;
    # s0 keeps the first neglected terms (~ b^3 s^(11/2), s^(9/2) b) below 1e-16.
    s0 = min(1e-4, (1e-6 / max(beta, 1e-300)) ** (2.0 / 3.0))
    x0 = s0 - 4.0 / 15.0 * beta * s0**2.5 - 4.0 / 35.0 * s0**3.5 + beta**2 / 15.0 * s0**4
    w0 = 1.0 - 2.0 / 3.0 * beta * s0**1.5 - 0.4 * s0**2.5 + 4.0 * beta**2 / 15.0 * s0**3

    if clip and beta > 0.0:
        def leave(_t, y):                            # F_n = 0 on the way out
            return y[0] + beta * y[1]
    else:
        def leave(_t, y):                            # xi = 0 on the way out
            return y[0]
    leave.terminal = True
    leave.direction = -1

    def turn(_t, y):                                 # maximum compression
        return y[1]
    turn.direction = -1

    t_end = 20.0
    while True:
        sol = solve_ivp(rhs, (s0, s0 + t_end), (x0, w0), method="DOP853", rtol=_RTOL,
                        atol=_ATOL, events=(leave, turn))
        if sol.status == 1:                          # separated
            t_c = float(sol.t_events[0][0])
            e = abs(float(sol.y_events[0][0][1]))
            x_max = float(sol.y_events[1][0][0]) if len(sol.t_events[1]) else 0.0
            return e, t_c, x_max
        if t_end > 1e6:                               # overdamped: no separation
            x_max = float(sol.y_events[1][0][0]) if len(sol.t_events[1]) else 0.0
            return 0.0, math.inf, x_max
        t_end *= 10.0


def _restitution_of_beta(beta, tension_damping):
    return _collision(float(beta), tension_damping == "clip")[0]


# ---------------------------------------------------------------------------
# public collision functions
# ---------------------------------------------------------------------------
def head_on_collision(damping_time_s, r1_m, r2_m, impact_velocity_m_s, mat: Material = GLASS,
                      tension_damping="allow") -> CollisionResult:
    """Head-on collision of two spheres under Eq. 2 alone (no adhesion).

    Integrates M_eff xi'' = -F_n(xi, xi') from xi = 0, xi' = v with
    ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-11) in dimensionless form.

    Parameters
    ----------
    damping_time_s : float
        A_n of Eq. 2, s (>= 0).
    r1_m, r2_m : float
        Radii, m.
    impact_velocity_m_s : float
        Normal approach velocity v_in, m/s (> 0).
    mat : Material
    tension_damping : {"allow", "clip"}
        "allow": the pair separates at xi = 0; "clip": the force is clipped at 0 and the
        pair separates where F_n returns to 0 (free flight afterwards).

    Returns
    -------
    CollisionResult
    """
    check("tension_damping", tension_damping)
    a_n = float(forces.validate_nonnegative("damping_time_s", damping_time_s))
    v = _check_velocity(impact_velocity_m_s)
    r_eff, m_eff = _pair(r1_m, r2_m, mat)
    xi0 = overlap_scale(m_eff, r_eff, mat, v)
    beta = 1.5 * a_n * v / xi0
    e, t_c, x_max = _collision(beta, tension_damping == "clip")
    return CollisionResult(e, t_c * xi0 / v, x_max * xi0, beta)


def head_on_restitution(damping_time_s, r1_m, r2_m, impact_velocity_m_s, mat: Material = GLASS,
                        tension_damping="allow"):
    """Coefficient of normal restitution e = |v_out| / v_in of the model (Eq. 2 only).

    Parameters
    ----------
    damping_time_s : array_like
        A_n, s (>= 0).
    r1_m, r2_m : array_like
        Radii, m.
    impact_velocity_m_s : array_like
        Impact velocity, m/s (> 0).
    mat : Material
    tension_damping : {"allow", "clip"}

    Returns
    -------
    e : float or ndarray
        In [0, 1]; 1 for A_n = 0.  e depends on the arguments only through the damping
        number beta = (3/2) A_n v^(1/5) (rho_el / M_eff)^(2/5), and decreases with v.
    """
    def one(a_n, r1, r2, v):
        return head_on_collision(a_n, r1, r2, v, mat, tension_damping).restitution

    out = np.vectorize(one, otypes=[float])(damping_time_s, r1_m, r2_m, impact_velocity_m_s)
    return out[()] if out.ndim == 0 else out


def damping_time_from_restitution(e, r_ref_m=REFERENCE_DIAMETER_M / 2,
                                  impact_velocity_m_s=REFERENCE_VELOCITY_M_S,
                                  mat: Material = GLASS, tension_damping="allow"):
    """Damping time A_n of Eq. 2 giving restitution ``e`` for a reference collision.

    The reference collision is head-on between two equal spheres of radius ``r_ref_m``
    at ``impact_velocity_m_s``.  Defaults: r_ref = 5 um (d_ref = 10 um), v_ref = 1 m/s;
    the study's default is e = :data:`DEFAULT_RESTITUTION` = 0.9
    (:func:`default_damping_time`).

    Parameters
    ----------
    e : float
        Coefficient of normal restitution, 0 < e <= 1.
    r_ref_m : float
        Radius of the two equal reference spheres, m.
    impact_velocity_m_s : float
        Reference impact velocity, m/s.
    mat : Material
    tension_damping : {"allow", "clip"}

    Returns
    -------
    damping_time_s : float
        A_n, s (0 for e = 1).  Found by Brent's method in the damping number beta.

    Raises
    ------
    ParameterError
        If e is not in (0, 1] (the message names ``e``), or other parameters are invalid.
    """
    check("tension_damping", tension_damping)
    e = float(e)
    if not (math.isfinite(e) and 0.0 < e <= 1.0):
        raise ParameterError(f"parameter e={plain(e)!r} (coefficient of restitution) must lie in (0, 1]")
    v = _check_velocity(impact_velocity_m_s)
    r_eff, m_eff = _pair(r_ref_m, r_ref_m, mat)
    xi0 = overlap_scale(m_eff, r_eff, mat, v)
    if e == 1.0:
        return 0.0

    def g(beta):
        return _restitution_of_beta(beta, tension_damping) - e

    lo, hi = 0.0, 0.1
    while g(hi) > 0.0:
        if hi >= _BETA_MAX:
            raise ParameterError(
                f"parameter e={plain(e)!r} is below the smallest restitution resolved "
                f"(e = {_restitution_of_beta(_BETA_MAX, tension_damping):.3g} at beta = {_BETA_MAX:g})")
        lo, hi = hi, min(4.0 * hi, _BETA_MAX)
    beta = brentq(g, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200)
    return beta * xi0 / (1.5 * v)


def default_damping_time(mat: Material = GLASS, tension_damping="allow"):
    """A_n for the documented default: e = 0.9, two d = 10 um spheres at 1 m/s."""
    return damping_time_from_restitution(DEFAULT_RESTITUTION, REFERENCE_DIAMETER_M / 2,
                                         REFERENCE_VELOCITY_M_S, mat, tension_damping)


# ---------------------------------------------------------------------------
# static adhesive contact
# ---------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Aspects:
    """The contact's aspects a static contact depends on: the model set and the adhesion
    and non-contact choices that replace its (analysis.model.parameters), and classic
    JKR's hysteresis.  Given explicitly, they take the place of the model alias."""

    model: str
    adhesion: str = "from-model"
    noncontact: str = "from-model"
    jkr_hysteresis: str = "on"

    @classmethod
    def of(cls, law) -> "Aspects":
        """The aspects of a law record (powderpack.lammps_input.LawSettings)."""
        return cls(law.model, law.adhesion, law.noncontact, law.jkr_hysteresis)

    def resolved(self) -> tuple[str, str]:
        """(adhesion, noncontact), each the model's where from-model; validates."""
        for name in ("model", "adhesion", "noncontact", "jkr_hysteresis"):
            check(name, getattr(self, name))
        return aspects(self)


def _aspects(model) -> Aspects:
    """A model name (the alias) or an Aspects record as Aspects."""
    return model if isinstance(model, Aspects) else Aspects(model)


def _static_force(xi, r1, r2, contact: Aspects, mat):
    """Quasi-static normal force (rate 0) at overlap xi (array), N; classic JKR on its
    held branch (the contact exists) with its hysteresis, else touching only at xi > 0."""
    adhesion, noncontact = contact.resolved()
    return np.asarray(forces.normal_force(-np.asarray(xi, dtype=float), r1, r2, contact.model, mat,
                                          adhesion=adhesion, noncontact=noncontact,
                                          touching=contact.jkr_hysteresis == "on"))


def _overlap_unit(r1, r2, mat):
    """Natural overlap scale of the adhesive contact, a0^2 / R_eff (Eq. 8), m."""
    r_eff = r1 * r2 / (r1 + r2)
    a0 = float(forces.jkr_touch_radius(r_eff, mat))
    if a0 > 0.0:
        return a0 * a0 / r_eff
    return mat.d_min_m


def _equilibrium_scalar(r1, r2, contact: Aspects, mat):
    r1 = float(forces.validate_radius("r1_m", r1))
    r2 = float(forces.validate_radius("r2_m", r2))
    if contact.resolved() == ("none", "none"):
        return 0.0
    unit = _overlap_unit(r1, r2, mat)
    grid = unit * np.geomspace(1e-10, 1e6, 1601)
    f = _static_force(grid, r1, r2, contact, mat)
    if f[0] >= 0.0:          # no attraction at touch (gamma = A_H = 0): rest at xi = 0
        return 0.0
    # first sign change - -> + : the stable equilibrium (dF/dxi > 0)
    idx = np.flatnonzero((f[:-1] < 0.0) & (f[1:] >= 0.0))
    if idx.size == 0:
        raise ParameterError("no equilibrium overlap found (check material parameters)")
    i = int(idx[0])

    def g(xi):
        return float(_static_force(xi, r1, r2, contact, mat))

    return brentq(g, grid[i], grid[i + 1], xtol=1e-16 * unit, rtol=1e-15, maxiter=200)


def equilibrium_overlap(r1_m, r2_m, model, mat: Material = GLASS):
    """Overlap of a pair at rest in static equilibrium, normal_force = 0, m.

    Parameters
    ----------
    r1_m, r2_m : array_like
        Radii, m.
    model : {"none", "jkr", "jkr+vdw"} or Aspects
        The model set, or an :class:`Aspects` record (its adhesion and non-contact
        aspects in place of the model's).
    mat : Material

    Returns
    -------
    overlap_m : float or ndarray
        The stable root xi_eq > 0 of F_n(xi) = 0 (Eq. 2 + Eq. 6 [+ vdW at D_min]), i.e.
        the first crossing from attraction to repulsion; 0 for model "none".
    """
    return _per_pair(_equilibrium_scalar, r1_m, r2_m, model, mat)


def _pulloff_scalar(r1, r2, contact: Aspects, mat):
    r1 = float(forces.validate_radius("r1_m", r1))
    r2 = float(forces.validate_radius("r2_m", r2))
    adhesion, noncontact = contact.resolved()
    if (adhesion, noncontact) == ("none", "none"):
        return 0.0
    xi_eq = _equilibrium_scalar(r1, r2, contact, mat)
    # classic JKR with its hysteresis holds into tension down to xi_c < 0: the scan
    # starts there; every other adhesion lets go at xi = 0
    held = adhesion == "jkr" and contact.jkr_hysteresis == "on"
    lo_xi = float(adhesion_jkr.separation_overlap(r1 * r2 / (r1 + r2), mat)) if held else 0.0
    candidates = [0.0]
    # h >= 0 branch (no contact): only vdW; -F is largest at h in [0, D_min] (clamp), i.e.
    # the one-sided limit xi -> 0- equals the value at h = D_min.
    candidates.append(-float(_static_force(-mat.d_min_m, r1, r2, contact, mat)))
    if xi_eq > 0.0:
        # xi -> 0+ one-sided limit (JKR switched on at a0) ...
        tiny = 1e-30 * xi_eq
        candidates.append(-float(_static_force(tiny, r1, r2, contact, mat)))
        # ... and the interior maximum of the tension on (lo_xi, xi_eq] (a grows like xi,
        # Hertz like xi^(3/2), so the tension first rises as xi grows from 0).
        u = np.linspace(0.0, 1.0, 2001)[1:]
        span = xi_eq - lo_xi
        tension = -_static_force(lo_xi + u * span, r1, r2, contact, mat)
        k = int(np.argmax(tension))
        candidates.append(float(tension[k]))
        lo = u[k - 1] if k > 0 else 0.0
        hi = u[min(k + 1, u.size - 1)]
        if hi > lo:
            res = minimize_scalar(
                lambda t: float(_static_force(lo_xi + t * span, r1, r2, contact, mat)),
                bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
            candidates.append(-float(res.fun))
    return max(candidates)


DAMPING_STEP_LIMIT = 1.0        # half the Verlet stability limit c dt / m = 2
DAMPING_BOUND_CONTACTS = 12     # the most equal spheres that can touch one


def damping_limited_dt(r_m: float, damping_time_s: float, mat: Material = GLASS,
                       limit: float = DAMPING_STEP_LIMIT,
                       n_contacts: int = DAMPING_BOUND_CONTACTS) -> float:
    """The largest time step, s, at which :func:`damping_step_ratio` of a particle of
    radius ``r_m`` with ``n_contacts`` adhered neighbours stays at ``limit``.

    The ratio is linear in dt, so dt = limit / max(normal, tangential ratio at dt = 1 s).
    The defaults (12 contacts, limit 1) keep a factor 2 in both the coordination and the
    stability limit: a bed that is denser or more overlapped than assumed stays stable.
    """
    per_second = damping_step_ratio(r_m, damping_time_s, 1.0, mat, n_contacts)
    return limit / max(per_second["normal"], per_second["tangential"])


def pulloff_force(r1_m, r2_m, model, mat: Material = GLASS):
    """Largest tension met when a resting pair is pulled apart quasi-statically, N.

    The path runs from :func:`equilibrium_overlap` through xi = 0 to h > D_max at zero
    rate.  Candidates: the interior maximum of -F_n on (0, xi_eq], the one-sided limit
    xi -> 0+ (JKR at a0, plus vdW at D_min), and the contact-free branch where only the
    vdW force acts and is largest (constant) for 0 <= h <= D_min.

    Parameters
    ----------
    r1_m, r2_m : array_like
        Radii, m.
    model : {"none", "jkr", "jkr+vdw"} or Aspects
        The model set, or an :class:`Aspects` record (its adhesion and non-contact
        aspects in place of the model's).
    mat : Material

    Returns
    -------
    force_n : float or ndarray
        Pull-off force, N, >= 0 (0 for model "none").
    """
    return _per_pair(_pulloff_scalar, r1_m, r2_m, model, mat)


def _per_pair(scalar, r1_m, r2_m, model, mat):
    """scalar(r1, r2, Aspects, mat) over broadcast radius arrays; a float for scalars."""
    contact = _aspects(model)
    out = np.vectorize(lambda a, b: scalar(a, b, contact, mat), otypes=[float])(r1_m, r2_m)
    return out[()] if out.ndim == 0 else out


def _snap_in_scalar(r1, r2, contact: Aspects, mat):
    from scipy.integrate import quad

    xi_eq = _equilibrium_scalar(r1, r2, contact, mat)    # validates; 0 without adhesion
    if xi_eq == 0.0:
        return 0.0

    def f(xi):
        return float(_static_force(xi, r1, r2, contact, mat))

    # xi < 0 is a gap h = -xi (vdW only: D_max cut-off, D_min clamp); JKR switches on at 0+
    pieces = [(0.0, xi_eq)]
    if contact.resolved()[1] == "hamaker":
        pieces = [(-mat.d_max_m, -mat.d_min_m), (-mat.d_min_m, 0.0)] + pieces
    return -sum(quad(f, a, b, epsabs=0.0, epsrel=1e-10, limit=200)[0] for a, b in pieces)


def snap_in_energy(r1_m, r2_m, model, mat: Material = GLASS):
    """Energy a pair gains as it snaps from out of range into adhesive contact at rest, J.

    W = -integral of F_n(xi) dxi (rate 0) from xi = -D_max (the van der Waals range; 0
    for model "jkr") to the equilibrium overlap of :func:`equilibrium_overlap`: the work
    of the attraction (Eq. 6, with the Hamaker force of item 4 for "jkr+vdw") less that of
    the Hertz repulsion (Eq. 2).  The contact gains it as kinetic energy and damps it.

    For model "jkr" W scales as Y^(-2/3): the JKR force is gamma R_eff times a function of
    xi / (a0^2 / R_eff), and a0^3 is proportional to gamma R_eff^2 / Y (Eq. 8).  Softening
    Y by S (the quick preset) multiplies it by S^(2/3), 34 at S = 200.

    Parameters as :func:`equilibrium_overlap`; returns energy_j, float or ndarray, >= 0
    (0 for model "none").
    """
    return _per_pair(_snap_in_scalar, r1_m, r2_m, model, mat)


def damping_step_ratio(r_m: float, damping_time_s: float, dt_s: float, mat: Material = GLASS,
                       n_contacts: int = 6) -> dict:
    """How close the explicit step is to the damping stability limit, for a particle of
    radius ``r_m`` held by ``n_contacts`` equal neighbours at the jkr+vdw equilibrium overlap.

    Velocity-Verlet with a velocity-proportional force c v is stable only while
    c dt / m stays below about 2.  Per contact (Eq. 2, Eq. 5):
    c_n = (3/2) A_n rho_el sqrt(xi), rho_el = 2Y/(3(1-nu^2)) sqrt(R_eff);
    c_t = A_t sqrt(R_eff xi), A_t = A_n Y/(1-nu^2), acting on the tangential-rotational mode
    of effective mass (2/7) m.  Both are summed over the contacts.  A diagnostic only
    (docs/performance.md: a bed at Y 1e-4 with ~0.1 R overlaps reached the limit).

    Returns
    -------
    dict
        ``overlap_m`` (equilibrium overlap), ``normal`` and ``tangential`` (sum of c dt/m).
    """
    r = float(r_m)
    xi = float(equilibrium_overlap(r, r, "jkr+vdw", mat))
    m = float(forces.sphere_mass(r, mat))
    r_eff = r / 2.0
    one_m_nu2 = 1.0 - mat.poisson ** 2
    rho_el = 2.0 * mat.youngs_pa / (3.0 * one_m_nu2) * math.sqrt(r_eff)
    c_n = 1.5 * damping_time_s * rho_el * math.sqrt(xi)
    c_t = damping_time_s * mat.youngs_pa / one_m_nu2 * math.sqrt(r_eff * xi)
    return {"overlap_m": xi, "normal": n_contacts * c_n * dt_s / m,
            "tangential": n_contacts * c_t * dt_s / (2.0 / 7.0 * m)}
