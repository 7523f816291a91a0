/* law_constants.h -- the law's switches, its Material (parameters and the choices
 * docs/study.md leaves open; the initialisers are the defaults, powder_parameters.h the
 * keywords and ranges) and the LawConstants derived from it once (the ContactModel of
 * contact.h: one choice per aspect).  Engine-free; SI units; equation numbers of
 * docs/study.md.
 *
 * Sign convention of every aspect: a normal force is the force on particle 1 along
 * e_n = (r1 - r2)/|r1 - r2|, positive = repulsive.
 */
#ifndef POWDERPACK_LAW_CONSTANTS_H
#define POWDERPACK_LAW_CONSTANTS_H

#include <cmath>

#include "adhesion_jkr.h"
#include "rolling_sds.h"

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
// rolling resistance: none, or the spring-dashpot-slider of LAMMPS `rolling sds` (rolling_sds.h)
enum class Rolling : int { None = 0, Sds = 1 };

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
  Rolling rolling = Rolling::None;
  double rolling_friction = 0.0;        // mu_r
  double rolling_stiffness = 1.0;       // kappa_r: k_r = kappa_r k_t
  double rolling_damping = 1.0;         // eta_r: gamma_r = eta_r A_t sqrt(R xi)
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
  bool rolls;                 // rolling sds
  double rolling_friction;    // mu_r
  double rolling_k_prefactor; // kappa_r 4G/(2-nu): k_r = rolling_k_prefactor sqrt(R xi)
  double rolling_c_prefactor; // eta_r A_t: gamma_r = rolling_c_prefactor sqrt(R xi)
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

/* The history of a contact, the aspects' declared slots in order: the tangential history
 * (3), classic JKR's touching flag (with its hysteresis), the rolling history (rolling sds). */
constexpr int kTangentialSlots = 3;
constexpr double kTangentialSign = -1.0;    // zeta turns over seen from the other atom
inline int rolling_offset(const LawConstants &c) {
  return kTangentialSlots + (c.jkr_holds ? classic_jkr::kHistorySlots : 0);
}
inline int history_width(const LawConstants &c) {
  return rolling_offset(c) + (c.rolls ? rolling_sds::kHistorySlots : 0);
}

/* Sign of history slot k when the contact is seen from the other atom: the tangential
 * history turns over, the classic JKR touching flag and the rolling history do not. */
inline double history_sign(const LawConstants &c, int k) {
  if (k < kTangentialSlots) return kTangentialSign;
  return (k < rolling_offset(c)) ? classic_jkr::kHistorySign : rolling_sds::kHistorySign;
}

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
  c.rolls = (m.rolling == Rolling::Sds);
  c.rolling_friction = m.rolling_friction;
  c.rolling_k_prefactor = m.rolling_stiffness * c.tangential_prefactor;
  c.rolling_c_prefactor = m.rolling_damping * c.tangential_damping;
  return c;
}

}    // namespace powderpack

#endif
