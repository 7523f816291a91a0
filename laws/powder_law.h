/* powder_law.h -- the powderpack force model as engine-free C++ functions.
 *
 * Equations are those of STUDY.md (numbers in comments).  SI units throughout.
 * Nothing here knows about LAMMPS: the pair style, the floor fix and any other
 * engine call these functions with plain numbers.  Every function is inline and
 * allocation-free; the only transcendental functions used are sqrt and cbrt,
 * and cbrt only for touching pairs (the JKR contact radius).
 *
 * Sign convention: a normal force is the force on particle 1 along
 * e_n = (r1 - r2)/|r1 - r2|, positive = repulsive.
 */
#ifndef POWDERPACK_POWDER_LAW_H
#define POWDERPACK_POWDER_LAW_H

#include <cmath>
#include <cstdint>
#include <cstring>

#include "adhesion_dmt.h"
#include "adhesion_jkr.h"

// the contact functions the pair loop calls once per contact: inlined there, whatever the
// compiler's size heuristics say (a call costs more than the function's own arithmetic)
#if defined(__GNUC__)
#define POWDERPACK_CONTACT_INLINE inline __attribute__((always_inline))
#else
#define POWDERPACK_CONTACT_INLINE inline
#endif

namespace powderpack {

constexpr double kPi = 3.14159265358979323846;

// sets I, II, III: an alias of (adhesion, noncontact) = (none, none), (jkr-paper, none),
// (jkr-paper, hamaker); an aspect given explicitly overrides the model's choice
enum class Model : int { None = 0, Jkr = 1, JkrVdw = 2 };
// contact adhesion: the model's, the paper's additive JKR (Eqs. 6-9), classic JKR with
// hysteresis (adhesion_jkr.h), DMT (adhesion_dmt.h), none
enum class Adhesion : int { FromModel = 0, JkrPaper = 1, Jkr = 2, Dmt = 3, None = 4 };
// non-contact attraction: the model's, the Hamaker force (item 4, Eq. 10), none
enum class NonContact : int { FromModel = 0, Hamaker = 1, None = 2 };
// classic JKR's hysteresis: the contact held into tension down to xi_c (On), or only
// while the surfaces overlap (Off: the total JKR force without the hold)
enum class JkrHysteresis : int { On = 0, Off = 1 };
enum class TensionDamping : int { Allow = 0, Clip = 1 };            // Eq. 2 as written / F_ve >= 0
// which F_n caps Eq. 5: the viscoelastic force, the net normal force, or |F_ne + 2 F_po|
// (the force without damping plus twice the adhesion's pull-off force: Thornton & Yin 1991,
// LAMMPS granular)
enum class FrictionNormal : int { Viscoelastic = 0, Total = 1, Pulloff = 2 };
// what the tangential history holds: zeta, F = -k_t zeta (Eq. 5, the paper's), or the
// elastic force itself, built up by -k_t v_t dt and scaled with k_t on unloading
enum class TangentialForm : int { Displacement = 0, Incremental = 1 };
// whether the Hamaker force (item 4) also acts between touching particles, clamped at
// D_min (On, STUDY.md as written), or only across a gap, h > 0 (Off: at touch the jump
// is then JKR's alone, the "non-bonded" reading of van der Waals)
enum class VdwContact : int { On = 0, Off = 1 };

/* Material and interaction constants plus the choices STUDY.md leaves open; the
 * initialisers are the defaults, powder_parameters.h the keywords and ranges. */
struct Material {
  double youngs_pa = 63e9;              // Y
  double poisson = 0.24;                // nu
  double friction = 0.5;                // mu
  double surface_energy_j_m2 = 0.05;    // gamma
  double hamaker_j = 1.0e-19;           // A_H
  double d_min_m = 1.65e-10;            // D_min
  double d_max_m = 1.0e-6;              // D_max
  double damping_time_s = 0.0;          // A_n of Eq. 2
  Model model = Model::JkrVdw;
  Adhesion adhesion = Adhesion::FromModel;
  NonContact noncontact = NonContact::FromModel;
  JkrHysteresis jkr_hysteresis = JkrHysteresis::On;
  TensionDamping tension_damping = TensionDamping::Allow;
  FrictionNormal friction_normal = FrictionNormal::Viscoelastic;
  TangentialForm tangential_form = TangentialForm::Displacement;
  VdwContact vdw_contact = VdwContact::On;
};

/* Constants derived once from a Material, so the pair loop does no divisions by
 * material constants and no pow(). */
struct LawConstants {
  double hertz_prefactor;     // 2Y/(3(1-nu^2)): rho_el = hertz_prefactor sqrt(R_eff)   (Eq. 4)
  double damping_time_s;      // A_n                                                    (Eq. 2)
  double tangential_prefactor;  // 4G/(2-nu)                                            (Eq. 5)
  double tangential_damping;  // A_t = A_n Y/(1-nu^2)                                    (Eq. 5)
  double friction;            // mu
  double jkr_q_prefactor;     // 8(1-nu^2) pi gamma / Y: |q| = jkr_q_prefactor R_eff^2  (Eq. 8)
  double jkr_force_prefactor; // 4 sqrt(pi gamma Y/(2(1-nu^2))): F = -pref a^(3/2)      (Eq. 6)
  double hamaker_j;           // A_H
  double d_min_m, d_max_m;
  double range_m;             // surface separation up to which the pair interacts
  double surface_energy_j_m2; // gamma
  double pulloff_scale;       // F_po / (pi gamma R_eff) of the adhesion (friction cap)
  Model model;
  Adhesion adhesion;          // resolved: never FromModel
  NonContact noncontact;      // resolved: never FromModel
  bool jkr_holds;             // classic JKR with its hysteresis: the touching flag is kept
  TensionDamping tension_damping;
  FrictionNormal friction_normal;
  TangentialForm tangential_form;
  VdwContact vdw_contact;
};

/* The aspects the model set stands for, where not given explicitly. */
inline Adhesion resolved_adhesion(const Material &m) {
  if (m.adhesion != Adhesion::FromModel) return m.adhesion;
  return (m.model == Model::None) ? Adhesion::None : Adhesion::JkrPaper;
}
inline NonContact resolved_noncontact(const Material &m) {
  if (m.noncontact != NonContact::FromModel) return m.noncontact;
  return (m.model == Model::JkrVdw) ? NonContact::Hamaker : NonContact::None;
}

/* Number of history doubles per contact: the tangential history (3) and the adhesion's. */
inline int history_width(const LawConstants &c) {
  return 3 + (c.jkr_holds ? classic_jkr::kHistorySlots : 0);
}

/* Sign of history slot k when the contact is seen from the other atom: the tangential
 * history turns over, the classic JKR touching flag does not. */
inline double history_sign(int k) { return (k < 3) ? -1.0 : classic_jkr::kHistorySign; }

/* The paper's additive JKR in scaled form (adhesion_jkr.h): F/(pi gamma R) =
 * (16/3) sigma^(3/2) - 8 alpha^(3/2), alpha from Eq. 8 (classic_jkr::scaled_contact_radius
 * solves the same quartic); its pull-off force is minus the minimum over sigma >= 0,
 * found by golden section on [0, 1] (where the one minimum lies), to ~1e-12 relative. */
inline double paper_jkr_pulloff_scale() {
  auto f = [](double sigma) {
    const double alpha = classic_jkr::scaled_contact_radius(sigma);
    return (16.0 / 3.0) * sigma * std::sqrt(sigma) - 8.0 * alpha * std::sqrt(alpha);
  };
  const double g = 0.6180339887498949;
  double lo = 0.0, hi = 1.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < 80; k++) {
    if (f1 < f2) {
      hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = f(x1);
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = f(x2);
    }
  }
  return -f(0.5 * (lo + hi));
}

/* F_po / (pi gamma R_eff) of each adhesion: paper's JKR ~9.7, classic 3, DMT 4, none 0. */
inline double pulloff_scale(Adhesion a) {
  switch (a) {
    case Adhesion::JkrPaper: return paper_jkr_pulloff_scale();
    case Adhesion::Jkr: return 3.0;
    case Adhesion::Dmt: return 4.0;
    default: return 0.0;
  }
}

inline LawConstants make_constants(const Material &m) {
  LawConstants c;
  const double one_m_nu2 = 1.0 - m.poisson * m.poisson;
  const double shear_pa = m.youngs_pa / (2.0 * (1.0 + m.poisson));
  c.hertz_prefactor = 2.0 * m.youngs_pa / (3.0 * one_m_nu2);
  c.damping_time_s = m.damping_time_s;
  c.tangential_prefactor = 4.0 * shear_pa / (2.0 - m.poisson);
  c.tangential_damping = m.damping_time_s * m.youngs_pa / one_m_nu2;
  c.friction = m.friction;
  c.jkr_q_prefactor = 8.0 * one_m_nu2 * kPi * m.surface_energy_j_m2 / m.youngs_pa;
  c.jkr_force_prefactor =
      4.0 * std::sqrt(kPi * m.surface_energy_j_m2 * m.youngs_pa / (2.0 * one_m_nu2));
  c.hamaker_j = m.hamaker_j;
  c.d_min_m = m.d_min_m;
  c.d_max_m = m.d_max_m;
  c.model = m.model;
  c.adhesion = resolved_adhesion(m);
  c.noncontact = resolved_noncontact(m);
  c.jkr_holds = (c.adhesion == Adhesion::Jkr && m.jkr_hysteresis == JkrHysteresis::On);
  // the non-contact range; classic JKR's reach into tension is added by
  // interaction_range once the largest radius is known
  c.range_m = (c.noncontact == NonContact::Hamaker) ? m.d_max_m : 0.0;
  c.surface_energy_j_m2 = m.surface_energy_j_m2;
  c.pulloff_scale = (m.friction_normal == FrictionNormal::Pulloff) ? pulloff_scale(c.adhesion) : 0.0;
  c.tension_damping = m.tension_damping;
  c.friction_normal = m.friction_normal;
  c.tangential_form = m.tangential_form;
  c.vdw_contact = m.vdw_contact;
  return c;
}

/* ---- normal, viscoelastic (Eq. 2, Eq. 4) ---------------------------------- */

/* F_ve = rho_el xi^(3/2) + (3/2) A_n rho_el sqrt(xi) dxi/dt, for xi > 0.
 * sqrt_overlap = sqrt(xi) is passed in because the caller needs it anyway. */
inline double viscoelastic_force(const LawConstants &c, double rho_el, double overlap_m,
                                 double sqrt_overlap, double overlap_rate_m_s) {
  double f = rho_el * sqrt_overlap * (overlap_m + 1.5 * c.damping_time_s * overlap_rate_m_s);
  if (c.tension_damping == TensionDamping::Clip && f < 0.0) f = 0.0;
  return f;
}

/* ---- JKR adhesion (Eq. 6, Eq. 8) ------------------------------------------- */

/* Cube root of x > 0 without libm's cbrt (frexp/ldexp calls: 16 % of the pair loop on a
 * settled bed, docs/performance.md).  Exponent/3 on the bit pattern gives a guess within
 * 3.2 %; two Halley steps y <- y (y^3 + 2x)/(2y^3 + x) (cubic convergence) bring the
 * relative error to 2.1e-5 and then 6.4e-15 (checked on 1e-290..1e290). */
inline double cbrt_positive(double x) {
  if (!(x > 1e-290 && x < 1e290)) return std::cbrt(x);    // outside the checked range
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = bits / 3 + 0x2a9f789300000000ULL;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int k = 0; k < 2; k++) {
    const double y3 = y * y * y;
    y *= (y3 + x + x) / (y3 + y3 + x);    // ratio first: no overflow near 1e290
  }
  return y;
}

/* Larger real root a of a^4 - 2 R xi a^2 - |q| a + R^2 xi^2 = 0, |q| = 8(1-nu^2) pi gamma R^2/Y.
 * Ferrari: for the depressed quartic a^4 + p a^2 + q a + r (p = -2R xi, r = R^2 xi^2 = p^2/4)
 * the resolvent cubic reduces to m^2 (m + p) = q^2/8, which has exactly one positive root m > -p.
 * Cardano in the cancellation-free form t = u + p^2/(9u), m = t - p/3 (all terms >= 0), then
 * a = (s + sqrt(2|q|/s - q^2/(4 m^2)))/2 with s = sqrt(2m), using m + p = q^2/(8 m^2). */
inline double jkr_contact_radius(double q_abs, double r_eff_m, double overlap_m) {
  const double p = -2.0 * r_eff_m * overlap_m;       // <= 0
  const double q2 = q_abs * q_abs;
  // depressed cubic in t (m = t - p/3): t^3 + P t + Q = 0, P = -p^2/3, Q = 2p^3/27 - q^2/8
  // -Q/2 + sqrt(Q^2/4 + P^3/27) with Q^2/4 + P^3/27 = q^2 (q^2/256 - p^3/216) > 0
  // (constant divisors as products: two divisions left, besides the cube root's)
  const double p2 = p * p;
  const double p3 = p2 * p;
  const double minus_half_q = 0.0625 * q2 - p3 * (1.0 / 27.0);   // both terms >= 0
  const double root = q_abs * std::sqrt(0.00390625 * q2 - p3 * (1.0 / 216.0));
  const double u = cbrt_positive(minus_half_q + root);
  const double m = u + p2 * (1.0 / 9.0) / u - p * (1.0 / 3.0);
  const double s = std::sqrt(2.0 * m);
  const double inv_m = 1.0 / m;
  // 2|q|/s - q^2/(4 m^2), with 2/s = s/m since s^2 = 2m
  const double inner = q_abs * s * inv_m - 0.25 * q2 * inv_m * inv_m;
  return 0.5 * (s + std::sqrt(inner));
}

/* F_JKR = -4 sqrt(pi a^3 gamma Y/(2(1-nu^2)))  (Eq. 6), attractive. */
inline double jkr_force(const LawConstants &c, double contact_radius_m) {
  return -c.jkr_force_prefactor * contact_radius_m * std::sqrt(contact_radius_m);
}

/* ---- Hamaker van der Waals (item 4 of STUDY.md, Eq. 10) ------------------- */

/* Hamaker (1937) sphere-sphere force at surface separation h (clamped at D_min by
 * the caller or here), negative = attractive.  Zero beyond D_max. */
inline double hamaker_force(const LawConstants &c, double r1_m, double r2_m, double h_m) {
  if (h_m > c.d_max_m) return 0.0;
  const double hs = (h_m > c.d_min_m) ? h_m : c.d_min_m;
  const double b = hs * (hs + 2.0 * r1_m + 2.0 * r2_m);   // h^2 + 2R1h + 2R2h
  const double b4 = b + 4.0 * r1_m * r2_m;
  const double r12 = r1_m * r2_m;
  const double num = 64.0 * r12 * r12 * r12 * (hs + r1_m + r2_m);
  const double den = b * b4;
  return -(c.hamaker_j / 6.0) * num / (den * den);
}

/* ---- total normal force of a pair at given overlap and rate ---------------- */

struct NormalForce {
  double total;         // on particle 1 along e_n, positive repulsive
  double viscoelastic;  // Eq. 2 part (used by the Coulomb cap by default)
  double sqrt_overlap;  // sqrt(xi) (0 if not touching), reused by the tangential law
  double elastic = 0.0; // F_ne: the contact force without damping, adhesion included
};

/* sqrt_r_eff passed in so the caller can take it from a per-pair cache. */
inline NormalForce normal_force(const LawConstants &c, double r1_m, double r2_m,
                                double r_eff_m, double sqrt_r_eff, double overlap_m,
                                double overlap_rate_m_s) {
  NormalForce out{0.0, 0.0, 0.0};
  if (overlap_m > 0.0) {
    const double rho_el = c.hertz_prefactor * sqrt_r_eff;
    const double sqrt_xi = std::sqrt(overlap_m);
    out.sqrt_overlap = sqrt_xi;
    out.viscoelastic = viscoelastic_force(c, rho_el, overlap_m, sqrt_xi, overlap_rate_m_s);
    out.total = out.viscoelastic;
    if (c.adhesion == Adhesion::JkrPaper) {
      const double a = jkr_contact_radius(c.jkr_q_prefactor * r_eff_m * r_eff_m, r_eff_m, overlap_m);
      out.total += jkr_force(c, a);
      if (c.friction_normal == FrictionNormal::Pulloff)
        out.elastic = rho_el * sqrt_xi * overlap_m + jkr_force(c, a);
    } else if (c.adhesion == Adhesion::Dmt) {
      const double fpo = dmt::pulloff_force(c.surface_energy_j_m2, r_eff_m);
      out.total -= fpo;
      out.elastic = rho_el * sqrt_xi * overlap_m - fpo;
    } else if (c.friction_normal == FrictionNormal::Pulloff) {
      out.elastic = rho_el * sqrt_xi * overlap_m;
    }
  }
  if (c.noncontact == NonContact::Hamaker && (overlap_m <= 0.0 || c.vdw_contact == VdwContact::On))
    out.total += hamaker_force(c, r1_m, r2_m, -overlap_m);
  return out;
}

/* Classic JKR's normal force of a pair in contact (classic_jkr::in_contact), at overlap
 * xi > xi_c and rate dxi/dt; sqrt_overlap holds the contact radius a (the tangential
 * stiffness 4G/(2-nu) a replaces Eq. 5's sqrt(R xi)).  The viscoelastic part (the cap
 * `ve`, and what `clip` keeps >= 0) is the elastic Hertz-of-a term plus its damping. */
inline NormalForce classic_jkr_normal_force(const LawConstants &c, double r1_m, double r2_m,
                                            double r_eff_m, double a0_m, double overlap_m,
                                            double overlap_rate_m_s) {
  NormalForce out{0.0, 0.0, 0.0};
  const double a = classic_jkr::contact_radius(a0_m, r_eff_m, overlap_m);
  const double f_el = classic_jkr::elastic_force(c.hertz_prefactor, r_eff_m, a);
  double f_ve = f_el + classic_jkr::damping_force(c.hertz_prefactor, c.damping_time_s, a, overlap_rate_m_s);
  if (c.tension_damping == TensionDamping::Clip && f_ve < 0.0) f_ve = 0.0;
  const double f_adh = jkr_force(c, a);
  out.viscoelastic = f_ve;
  out.total = f_ve + f_adh;
  out.elastic = f_el + f_adh;
  out.sqrt_overlap = a;
  // in contact, also in tension: the Hamaker force only if it acts between touching pairs
  if (c.noncontact == NonContact::Hamaker && c.vdw_contact == VdwContact::On)
    out.total += hamaker_force(c, r1_m, r2_m, -overlap_m);
  return out;
}

/* |F_n| that caps Eq. 5 under the chosen reading; pulloff_scale = F_po/(pi gamma R_eff) of
 * the contact's adhesion (c.pulloff_scale for a pair, 0 at the floor). */
inline double friction_cap_force(const LawConstants &c, const NormalForce &fn, double pulloff_scale,
                                 double r_eff_m) {
  switch (c.friction_normal) {
    case FrictionNormal::Viscoelastic: return fn.viscoelastic;
    case FrictionNormal::Total: return fn.total;
    default:
      return std::fabs(fn.elastic + 2.0 * pulloff_scale * kPi * c.surface_energy_j_m2 * r_eff_m);
  }
}

/* Surface separation (m) up to which a pair interacts, with largest radius max_radius_m:
 * the Hamaker range D_max, and classic JKR's hold into tension, |xi_c| of the two
 * largest particles (xi_c ~ R_eff^(1/3): the largest R_eff has the longest reach). */
inline double interaction_range(const LawConstants &c, double max_radius_m) {
  double range = c.range_m;
  if (c.jkr_holds && max_radius_m > 0.0) {
    const double r_eff = 0.5 * max_radius_m;
    const double reach = -classic_jkr::separation_overlap(
        classic_jkr::touch_radius(c.jkr_q_prefactor, r_eff), r_eff);
    if (reach > range) range = reach;
  }
  return range;
}

/* ---- tangential, modified Cundall-Strack (Eq. 5) --------------------------- */

/* One step of the tangential law for a touching pair, with sqrt(R_eff xi) given (the
 * pair loop has sqrt(R_eff) and sqrt(xi) already).
 *  zeta[3]   : tangential displacement (m), in: previous value (already rotated into
 *              the current tangent plane), out: updated (and truncated when sliding);
 *  vt[3]     : relative tangential velocity at the contact point (m/s);
 *  ft[3]     : out, tangential force on particle 1 (N);
 *  fn_cap    : |F_n| that sets the Coulomb limit (N);
 *  dt_s      : time step; 0 means "do not advance the history" (setup step);
 *  slide_loss_j : if given, increased by the spring energy k_t |zeta|^2 / 2 that the
 *              truncation removes when the contact slides (J; a diagnostic).
 * Returns 1 if the contact slides, 0 if it sticks. */
inline int tangential_force_sqrt(const LawConstants &c, double sqrt_rxi, double fn_cap,
                                 const double vt[3], double dt_s, double zeta[3], double ft[3],
                                 double *slide_loss_j = nullptr) {
  zeta[0] += vt[0] * dt_s;
  zeta[1] += vt[1] * dt_s;
  zeta[2] += vt[2] * dt_s;
  const double kt = c.tangential_prefactor * sqrt_rxi;     // 4G/(2-nu) sqrt(R xi)
  const double ct = c.tangential_damping * sqrt_rxi;       // A_t sqrt(R xi)
  ft[0] = -(kt * zeta[0] + ct * vt[0]);
  ft[1] = -(kt * zeta[1] + ct * vt[1]);
  ft[2] = -(kt * zeta[2] + ct * vt[2]);
  const double ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
  const double limit = c.friction * std::fabs(fn_cap);
  if (ft2 <= limit * limit) return 0;
  // sliding: cap at mu|F_n| and truncate zeta so that the spring alone carries it
  const double scale = limit / std::sqrt(ft2);
  ft[0] *= scale;
  ft[1] *= scale;
  ft[2] *= scale;
  const double inv_kt = (kt > 0.0) ? 1.0 / kt : 0.0;
  const double trial2 = zeta[0] * zeta[0] + zeta[1] * zeta[1] + zeta[2] * zeta[2];
  zeta[0] = -ft[0] * inv_kt;
  zeta[1] = -ft[1] * inv_kt;
  zeta[2] = -ft[2] * inv_kt;
  if (slide_loss_j)
    *slide_loss_j += 0.5 * kt * (trial2 - (zeta[0] * zeta[0] + zeta[1] * zeta[1] + zeta[2] * zeta[2]));
  return 1;
}

/* k_t = 4G/(2-nu) sqrt(R_eff xi) one step earlier, at xi - xidot dt (0 before first
 * touch): the spring's gain and the incremental form's rescaling both need it. */
inline double tangential_stiffness_before(const LawConstants &c, double sqrt_r_eff,
                                          double overlap_m, double overlap_rate_m_s,
                                          double dt_s) {
  const double before = overlap_m - overlap_rate_m_s * dt_s;
  return (before > 0.0) ? c.tangential_prefactor * sqrt_r_eff * std::sqrt(before) : 0.0;
}

/* Energy (J) the Mindlin spring of Eq. 5 gains in one step without any work being done
 * on it: its stiffness k_t = 4G/(2-nu) sqrt(R_eff xi) changes with the overlap while the
 * stored displacement zeta is held, so U = k_t |zeta|^2 / 2 changes by
 * dU = |zeta|^2 dk_t / 2.  Positive while the contact loads, negative while it unloads;
 * over a closed cycle in (xi, zeta) the sum need not vanish: the displacement form of
 * Eq. 5 (the paper's) is not conservative.  The previous overlap is xi - xidot dt (the
 * pair has moved by its overlap rate over the step), clamped at first touch.  A
 * diagnostic only: it does not change any force.
 *  sqrt_r_eff : sqrt(R_eff) (m^1/2); zeta2_m2 : |zeta|^2 before this step's increment. */
inline double spring_stiffening_energy(const LawConstants &c, double sqrt_r_eff,
                                       double overlap_m, double overlap_rate_m_s,
                                       double dt_s, double zeta2_m2) {
  if (zeta2_m2 == 0.0 || dt_s == 0.0 || overlap_m <= 0.0) return 0.0;
  const double kt = c.tangential_prefactor * sqrt_r_eff * std::sqrt(overlap_m);
  return 0.5 * zeta2_m2 *
         (kt - tangential_stiffness_before(c, sqrt_r_eff, overlap_m, overlap_rate_m_s, dt_s));
}

/* Energy bookkeeping of tangential springs (J; diagnostics, no force depends on it). */
struct SpringLedger {
  double gained = 0.0;        // from stiffness changes at a fixed history
  double slide_loss = 0.0;    // removed by the truncation when the contact slides
  double held = 0.0;          // held by the spring after the step
};

/* One step of Eq. 5 in the chosen form, for a touching pair, with its energy ledger.
 *  hist[3] : Displacement: zeta (m); Incremental: the elastic tangential force F_s on
 *            particle 1 (N); in: previous value rotated into the tangent plane, out: new;
 *  sqrt_r_eff, sqrt_rxi, overlap_m, overlap_rate_m_s: sqrt(R_eff), sqrt(R_eff xi) and the
 *            contact now (the overlap one step earlier is xi - xidot dt);
 *  fn_cap, vt, dt_s, ft : as for tangential_force_sqrt; ledger may be nullptr.
 * Incremental (Thornton et al. 2013; LAMMPS "mindlin_rescale/force"): F_s += -k_t v_t dt,
 * and F_s is scaled by k_t(xi)/k_t(xi_before) while the contact unloads, so that no
 * stiffness change adds energy (at fixed F_s the energy |F_s|^2/(2 k_t) falls as k_t
 * rises).  Sliding: the spring carries the capped force in both forms.
 * Returns 1 if the contact slides, 0 if it sticks. */
POWDERPACK_CONTACT_INLINE int tangential_step(const LawConstants &c, double sqrt_r_eff, double sqrt_rxi,
                           double overlap_m, double overlap_rate_m_s, double fn_cap,
                           const double vt[3], double dt_s, double hist[3], double ft[3],
                           SpringLedger *ledger) {
  const double kt = c.tangential_prefactor * sqrt_rxi;
  const bool incremental = (c.tangential_form == TangentialForm::Incremental);
  double h2 = hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2];
  // k_t one step earlier (one sqrt): for the ledger's gain and the incremental rescaling
  const double kb = (dt_s > 0.0 && h2 > 0.0 && (ledger || incremental))
                        ? tangential_stiffness_before(c, sqrt_r_eff, overlap_m, overlap_rate_m_s, dt_s)
                        : kt;
  if (!incremental) {
    double loss = 0.0;
    const int slid = tangential_force_sqrt(c, sqrt_rxi, fn_cap, vt, dt_s, hist, ft, &loss);
    if (ledger) {
      ledger->gained += 0.5 * h2 * (kt - kb);    // |zeta|^2 dk_t / 2 at the held zeta
      ledger->slide_loss += loss;
      ledger->held += 0.5 * kt * (hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2]);
    }
    return slid;
  }
  if (dt_s > 0.0 && h2 > 0.0 && kt > 0.0 && kb > 0.0) {
    if (kt < kb) {    // unloading: F_s -> F_s k_t/k_before, energy falls by the same ratio
      const double ratio = kt / kb;
      if (ledger) ledger->gained += 0.5 * h2 / kb * (ratio - 1.0);
      hist[0] *= ratio;
      hist[1] *= ratio;
      hist[2] *= ratio;
    } else if (ledger) {    // loading at fixed F_s: |F_s|^2/(2k) falls as k rises
      ledger->gained += 0.5 * h2 * (1.0 / kt - 1.0 / kb);
    }
  }
  hist[0] -= kt * vt[0] * dt_s;
  hist[1] -= kt * vt[1] * dt_s;
  hist[2] -= kt * vt[2] * dt_s;
  const double ct = c.tangential_damping * sqrt_rxi;
  ft[0] = hist[0] - ct * vt[0];
  ft[1] = hist[1] - ct * vt[1];
  ft[2] = hist[2] - ct * vt[2];
  const double ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
  const double limit = c.friction * std::fabs(fn_cap);
  const double inv_2kt = (kt > 0.0) ? 0.5 / kt : 0.0;
  int slid = 0;
  if (ft2 > limit * limit) {
    const double scale = limit / std::sqrt(ft2);
    ft[0] *= scale;
    ft[1] *= scale;
    ft[2] *= scale;
    if (ledger)
      ledger->slide_loss += inv_2kt * (hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2]
                                       - limit * limit);
    hist[0] = ft[0];
    hist[1] = ft[1];
    hist[2] = ft[2];
    slid = 1;
  }
  if (ledger) ledger->held += inv_2kt * (hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2]);
  return slid;
}

/* Rotate a stored tangential displacement into the tangent plane of normal n
 * (unit), keeping its length (the contact frame turns with the pair). */
inline void project_to_tangent_plane(const double n[3], double zeta[3]) {
  const double old2 = zeta[0] * zeta[0] + zeta[1] * zeta[1] + zeta[2] * zeta[2];
  if (old2 == 0.0) return;
  const double zn = zeta[0] * n[0] + zeta[1] * n[1] + zeta[2] * n[2];
  zeta[0] -= zn * n[0];
  zeta[1] -= zn * n[1];
  zeta[2] -= zn * n[2];
  const double new2 = zeta[0] * zeta[0] + zeta[1] * zeta[1] + zeta[2] * zeta[2];
  if (new2 > 0.0) {
    const double s = std::sqrt(old2 / new2);
    zeta[0] *= s;
    zeta[1] *= s;
    zeta[2] *= s;
  }
}

/* Collision time of Eq. 13: T_col = 3.21 (M_eff/rho_el)^(2/5) v^(-1/5). */
inline double collision_time(const LawConstants &c, double m_eff_kg, double r_eff_m,
                             double impact_velocity_m_s) {
  const double rho_el = c.hertz_prefactor * std::sqrt(r_eff_m);
  return 3.21 * std::pow(m_eff_kg / rho_el, 0.4) * std::pow(impact_velocity_m_s, -0.2);
}

}    // namespace powderpack

#endif
