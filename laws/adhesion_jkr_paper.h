/* adhesion_jkr_paper.h -- the paper's additive JKR as a contact-adhesion sub-model (docs/study.md Eq. 6,
 * Eq. 8): Eq. 6 of the contact radius of Eq. 8 added to the Hertz force, switched on with
 * its finite value at first touch; no history slot, range 0, pull-off 9.69 pi gamma R.
 * Engine-free, SI units; the only transcendental functions are sqrt and the cube root.
 */
#ifndef POWDERPACK_ADHESION_JKR_PAPER_H
#define POWDERPACK_ADHESION_JKR_PAPER_H

#include "cube_root.h"
#include "law_constants.h"

namespace powderpack {

/* ---- JKR adhesion (Eq. 6, Eq. 8) ------------------------------------------- */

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

}    // namespace powderpack

#endif
