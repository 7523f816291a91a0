/* contact.h -- one step of a contact of the composed law, engine-free: the normal force of
 * the chosen aspects (elastic + damping, contact adhesion, non-contact attraction), the
 * friction cap of the chosen reading, the tangential step of Eq. 5 and the rolling
 * resistance.  Both the pair
 * style (PairPowder::compute) and the floor (FixPowderFloor::post_force) call it, so a
 * pair contact and a floor contact are one law.  Dispatch is on the contact's kind, a
 * compile-time constant, and on the model's switches (no virtual calls in the loop).
 * SI units; docs/model.md, "The contact as aspects".
 */
#ifndef POWDERPACK_CONTACT_H
#define POWDERPACK_CONTACT_H

#include "powder_law.h"

#include <cmath>

namespace powderpack {

/* One choice per aspect (adhesion, noncontact, jkr_hysteresis, tension_damping,
 * friction_normal, tangential_form, vdw_contact, rolling) with the constants derived from the
 * material: make_constants builds it. */
using ContactModel = LawConstants;

/* Which contact: a pair whose Eq. 5 stiffness uses Hertz's radius sqrt(R xi) (adhesion
 * jkr-paper, dmt, none), a pair under classic JKR (the JKR radius a), or the floor
 * (R2, m2 -> infinity, no attraction: STUDY.md item 5). */
enum class ContactKind { Pair, ClassicJkrPair, Wall };

/* The contact's sizes and normal motion. */
struct ContactState {
  double r1_m, r2_m;          // radii (r2 unused at the floor)
  double r_eff_m, sqrt_r_eff;  // R_eff (R at the floor) and its root
  double touch_radius_m;      // classic JKR's a0, else unused
  double overlap_m;           // xi (classic JKR: may be < 0 while the contact holds)
  double overlap_rate_m_s;    // dxi/dt
};

/* The floor's normal force: Eq. 2 with R_eff = R, no attraction (item 5). */
POWDERPACK_CONTACT_INLINE NormalForce wall_normal_force(const ContactModel &c, double sqrt_r_m,
                                                        double overlap_m, double overlap_rate_m_s) {
  const double rho_el = c.hertz_prefactor * sqrt_r_m;
  const double sqrt_xi = std::sqrt(overlap_m);
  NormalForce out{0.0, 0.0, sqrt_xi};
  out.viscoelastic = viscoelastic_force(c, rho_el, overlap_m, sqrt_xi, overlap_rate_m_s);
  out.total = out.viscoelastic;
  if (c.friction_normal == FrictionNormal::Pulloff) out.elastic = rho_el * sqrt_xi * overlap_m;
  return out;
}

/* The normal phase of a contact step: its normal force (on particle 1 along e_n, positive
 * repulsive), the radius of Eq. 5's stiffness and the friction cap. */
struct ContactNormal {
  NormalForce force;
  double stiffness_radius;    // Eq. 5's sqrt(R xi), or the JKR radius a under classic JKR
  double cap;                 // |F_n| of the Coulomb limit
};

template <ContactKind Kind>
POWDERPACK_CONTACT_INLINE ContactNormal contact_normal(const ContactModel &c, const ContactState &s) {
  ContactNormal out;
  double pulloff_scale = c.pulloff_scale;
  if constexpr (Kind == ContactKind::Wall) {
    out.force = wall_normal_force(c, s.sqrt_r_eff, s.overlap_m, s.overlap_rate_m_s);
    out.stiffness_radius = std::sqrt(s.r1_m * s.overlap_m);    // one root (the floor's bits)
    pulloff_scale = 0.0;
  } else if constexpr (Kind == ContactKind::ClassicJkrPair) {
    out.force = classic_jkr_normal_force(c, s.r1_m, s.r2_m, s.r_eff_m, s.touch_radius_m, s.overlap_m,
                                         s.overlap_rate_m_s);
    out.stiffness_radius = out.force.sqrt_overlap;
  } else {
    out.force = normal_force(c, s.r1_m, s.r2_m, s.r_eff_m, s.sqrt_r_eff, s.overlap_m, s.overlap_rate_m_s);
    out.stiffness_radius = s.sqrt_r_eff * out.force.sqrt_overlap;
  }
  out.cap = friction_cap_force(c, out.force, pulloff_scale, s.r_eff_m);
  return out;
}

/* The tangential phase: Eq. 5 capped by the normal phase's cap; writes ft on particle 1.
 *  hist : the contact's tangential history (3 doubles), already turned into the tangent
 *         plane; updated when dt_s > 0 (dt_s = 0: the setup computation);
 *  vt   : the relative tangential velocity at the contact point (m/s);
 *  ledger : the springs' energy ledger of this step (may be nullptr). */
POWDERPACK_CONTACT_INLINE void contact_tangential(const ContactModel &c, const ContactState &s,
                                                  const ContactNormal &normal, const double vt[3],
                                                  double dt_s, double *hist, double ft[3],
                                                  SpringLedger *ledger) {
  tangential_step(c, s.sqrt_r_eff, normal.stiffness_radius, s.overlap_m, s.overlap_rate_m_s, normal.cap,
                  vt, dt_s, hist, ft, ledger);
}

/* The rolling phase (rolling sds, rolling_sds.h): the rolling resistance's torque on
 * particle 1 (particle 2 takes minus it), capped by mu_r times the normal phase's cap.
 *  relrot : w1 - w2 (w1 at the floor); n : e_n; xi : the rolling history (3 doubles),
 *           already turned into the tangent plane; updated when dt_s > 0. */
POWDERPACK_CONTACT_INLINE void contact_rolling(const ContactModel &c, const ContactState &s,
                                               const ContactNormal &normal, const double relrot[3],
                                               const double n[3], double dt_s, double *xi,
                                               double torque1[3]) {
  rolling_sds::rolling_torque(s.r_eff_m, c.rolling_k_prefactor * normal.stiffness_radius,
                              c.rolling_c_prefactor * normal.stiffness_radius,
                              c.rolling_friction * std::fabs(normal.cap), relrot, n, dt_s, xi, torque1);
}

/* One step of a touching contact, both phases: its normal force, and ft on particle 1.
 * The pair loop calls the two phases itself, the normal one before it computes the
 * contact-point velocity (the same arithmetic; fewer values live at once). */
template <ContactKind Kind>
POWDERPACK_CONTACT_INLINE NormalForce contact_step(const ContactModel &c, const ContactState &s,
                                                   const double vt[3], double dt_s, double *hist,
                                                   double ft[3], SpringLedger *ledger) {
  const ContactNormal normal = contact_normal<Kind>(c, s);
  contact_tangential(c, s, normal, vt, dt_s, hist, ft, ledger);
  return normal.force;
}

}    // namespace powderpack

#endif
