/* noncontact_hamaker.h -- the non-contact attraction aspect: the Hamaker sphere-sphere force (docs/study.md
 * item 4, Eq. 10), clamped at D_min, zero beyond D_max (the range).  Engine-free, SI units.
 */
#ifndef POWDERPACK_NONCONTACT_HAMAKER_H
#define POWDERPACK_NONCONTACT_HAMAKER_H

#include "law_constants.h"

namespace powderpack {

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

}    // namespace powderpack

#endif
