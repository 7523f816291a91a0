/* powder_law.h -- the powderpack force model as engine-free C++ functions: the aspects
 * (law_constants.h, elastic_damping.h, adhesion_jkr_paper.h, adhesion_jkr.h,
 * adhesion_dmt.h, noncontact_hamaker.h, tangential.h) and their composition into a pair's
 * normal force, the friction cap and the interaction range; contact.h puts them into one
 * contact step.
 *
 * Equations are those of docs/study.md (numbers in comments).  SI units throughout.
 * Nothing here knows about LAMMPS: the pair style, the floor fix and any other
 * engine call these functions with plain numbers.  Every function is inline and
 * allocation-free; the only transcendental functions used are sqrt and cbrt,
 * and cbrt only for touching pairs (the JKR contact radius).
 */
#ifndef POWDERPACK_POWDER_LAW_H
#define POWDERPACK_POWDER_LAW_H

#include <cmath>

#include "adhesion_dmt.h"
#include "adhesion_jkr.h"
#include "adhesion_jkr_paper.h"
#include "elastic_damping.h"
#include "law_constants.h"
#include "noncontact_hamaker.h"
#include "tangential.h"

namespace powderpack {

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

/* Collision time of Eq. 13: T_col = 3.21 (M_eff/rho_el)^(2/5) v^(-1/5). */
inline double collision_time(const LawConstants &c, double m_eff_kg, double r_eff_m,
                             double impact_velocity_m_s) {
  const double rho_el = c.hertz_prefactor * std::sqrt(r_eff_m);
  return 3.21 * std::pow(m_eff_kg / rho_el, 0.4) * std::pow(impact_velocity_m_s, -0.2);
}

}    // namespace powderpack

#endif
