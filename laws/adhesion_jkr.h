/* adhesion_jkr.h -- classic JKR (Johnson, Kendall & Roberts 1971) as a contact-adhesion
 * sub-model: the total JKR force with its hysteresis, as LAMMPS `pair_style granular ...
 * jkr` and EDEM's JKR v2 use it.  Engine-free plain functions, SI units; docs/model.md,
 * "Classic JKR".
 *
 * With w = 2 gamma the work of adhesion, E* = Y/(2(1-nu^2)) and a0^3 = K = 4 pi gamma R^2/E*
 * (the touch radius of docs/study.md Eq. 8, K = 8(1-nu^2) pi gamma R^2/Y):
 *   overlap    xi = a^2/R - sqrt(2 pi w a/E*)     (Eq. 8 is its square: (a^2 - R xi)^2 = K a)
 *   force      F  = 4 E* a^3/(3R) - 4 sqrt(pi gamma E* a^3)  (Hertz of a, plus Eq. 6 of a)
 * In the scaled variables alpha = a/a0, sigma = R xi/a0^2 the overlap relation is
 * sigma = alpha^2 - sqrt(alpha) and F = pi gamma R ((16/3) alpha^3 - 8 alpha^(3/2)).
 * Touch and separation: the contact forms when the surfaces meet (xi = 0, F = -(8/3) pi gamma R)
 * and holds into tension until the end of the stable branch, d xi/d a = 0 at
 * alpha^3 = 1/16, sigma_c = -(3/4) 4^(-1/3), i.e. xi_c = -(3/4) (pi^2 w^2 R/E*^2)^(1/3),
 * where F = -(5/3) pi gamma R.  Under load control the pull-off force is the minimum of F,
 * 3 pi gamma R = 1.5 pi w R, at alpha^(3/2) = 3/4.
 * History: one slot, the "touching" flag (1 while the contact holds, 0 otherwise), the
 * same for both atoms of the pair (sign +1 on transfer).
 * Friction cap: the LAMMPS/Thornton & Yin (1991) reading mu |F_ne + 2 F_po| uses the
 * force without damping F_ne and F_po = 3 pi gamma R.
 * Damping: Eq. 2's term is (dF_Hertz/dxi) A_n dxi/dt = 2 E* a_H A_n dxi/dt; here the
 * same with the JKR contact radius a in place of a_H = sqrt(R xi).
 */
#ifndef POWDERPACK_ADHESION_JKR_H
#define POWDERPACK_ADHESION_JKR_H

#include <cmath>

#include "cube_root.h"

namespace powderpack {
namespace classic_jkr {

constexpr double kPi = 3.14159265358979323846;
// sigma_c = -(3/4) 4^(-1/3): the end of the stable branch in scaled overlap
constexpr double kSigmaSeparate = -0.4724703937105774;
constexpr int kHistorySlots = 1;      // the touching flag
constexpr double kHistorySign = 1.0;  // a flag: the same seen from either atom

/* alpha = a/a0 on the stable branch of sigma = alpha^2 - sqrt(alpha), sigma >= sigma_c.
 * With u = sqrt(alpha): u^4 - u - sigma = 0, = (u^2 + m)^2 - (s u + 1/(2s))^2 with s = sqrt(2m)
 * and m the positive root of m^3 + sigma m - 1/8 = 0.  Its discriminant 1/256 + sigma^3/27
 * vanishes exactly at sigma_c, so Cardano's single real root serves the whole branch, in the
 * cancellation-free form m = (1/8)/(A^2 + A B + B^2), A = cbrt(1/16 + sqrt(1/256 + sigma^3/27)),
 * B = sigma/(3A); the larger root u = (s + sqrt(2/s - 2m))/2 is the stable branch. */
inline double scaled_contact_radius(double sigma) {
  const double disc = 0.00390625 + sigma * sigma * sigma * (1.0 / 27.0);
  const double big_a = cbrt_positive(0.0625 + std::sqrt(disc > 0.0 ? disc : 0.0));
  const double b = sigma / (3.0 * big_a);
  const double m = 0.125 / (big_a * big_a + big_a * b + b * b);
  const double s = std::sqrt(2.0 * m);
  const double inner = 2.0 / s - 2.0 * m;
  const double u = 0.5 * (s + std::sqrt(inner > 0.0 ? inner : 0.0));
  return u * u;
}

/* a0 = K^(1/3) (m), K = jkr_q_prefactor R^2 (powder_law.h LawConstants). */
inline double touch_radius(double jkr_q_prefactor, double r_eff_m) {
  return cbrt_positive(jkr_q_prefactor * r_eff_m * r_eff_m);
}

/* Separation overlap xi_c < 0 (m): the contact holds while xi > xi_c. */
inline double separation_overlap(double touch_radius_m, double r_eff_m) {
  return kSigmaSeparate * touch_radius_m * touch_radius_m / r_eff_m;
}

/* Contact radius a (m) at overlap xi >= xi_c (Hertz's sqrt(R xi) without adhesion). */
inline double contact_radius(double touch_radius_m, double r_eff_m, double overlap_m) {
  if (touch_radius_m == 0.0) return std::sqrt(r_eff_m * overlap_m);
  const double sigma = r_eff_m * overlap_m / (touch_radius_m * touch_radius_m);
  return touch_radius_m * scaled_contact_radius(sigma);
}

/* Elastic part 4 E* a^3/(3R) = hertz_prefactor a^3/R (N, repulsive). */
inline double elastic_force(double hertz_prefactor, double r_eff_m, double a_m) {
  return hertz_prefactor * a_m * a_m * a_m / r_eff_m;
}

/* Damping (3/2) A_n hertz_prefactor a dxi/dt = 2 E* a A_n dxi/dt (N). */
inline double damping_force(double hertz_prefactor, double damping_time_s, double a_m,
                            double overlap_rate_m_s) {
  return 1.5 * damping_time_s * hertz_prefactor * a_m * overlap_rate_m_s;
}

/* Pull-off force 3 pi gamma R (N, > 0) of the load-controlled test. */
inline double pulloff_force(double surface_energy_j_m2, double r_eff_m) {
  return 3.0 * kPi * surface_energy_j_m2 * r_eff_m;
}

/* Touch/separate rule: the pair is in contact at overlap xi given whether it was in
 * contact a step before. */
inline bool in_contact(bool was_touching, double overlap_m, double separation_overlap_m) {
  return overlap_m > 0.0 || (was_touching && overlap_m > separation_overlap_m);
}

}    // namespace classic_jkr
}    // namespace powderpack

#endif
