/* elastic_damping.h -- the elastic + damping aspect: Hertz with Brilliantov damping (docs/study.md
 * Eq. 2, Eq. 4), engine-free, SI units.
 */
#ifndef POWDERPACK_ELASTIC_DAMPING_H
#define POWDERPACK_ELASTIC_DAMPING_H

#include "law_constants.h"

namespace powderpack {

/* ---- normal, viscoelastic (Eq. 2, Eq. 4) ---------------------------------- */

/* F_ve = rho_el xi^(3/2) + (3/2) A_n rho_el sqrt(xi) dxi/dt, for xi > 0.
 * sqrt_overlap = sqrt(xi) is passed in because the caller needs it anyway. */
inline double viscoelastic_force(const LawConstants &c, double rho_el, double overlap_m,
                                 double sqrt_overlap, double overlap_rate_m_s) {
  double f = rho_el * sqrt_overlap * (overlap_m + 1.5 * c.damping_time_s * overlap_rate_m_s);
  if (c.tension_damping == TensionDamping::Clip && f < 0.0) f = 0.0;
  return f;
}

}    // namespace powderpack

#endif
