/* rolling_sds.h -- the rolling aspect: the spring-dashpot-slider rolling resistance of
 * LAMMPS `pair_style granular ... rolling sds` (Luding 2008; Wang et al., Particuology 23
 * (2015) 49, Eq. 31 for the rolling velocity).  Engine-free, SI units; docs/model.md,
 * "Rolling resistance".
 *
 * Rolling velocity v_r = R_eff (w1 - w2) x e_n; its history xi_r (m) grows by v_r dt; the
 * rolling "force" F_r = -k_r xi_r - gamma_r v_r is capped at mu_r |F_n| (the same F_n as
 * the Coulomb cap of Eq. 5, the reading friction_normal picks) and, when capped, xi_r is
 * set so that spring and dashpot together give the capped F_r (as LAMMPS does).  The
 * torque on particle 1 is R_eff e_n x F_r, on particle 2 its opposite: a resistance to the
 * relative rotation alone, no force.  A sphere on a plane holds against a slope while
 * tan(theta) < mu_r (the torque limit mu_r R N against the friction's f R = m g sin R).
 * Stiffness and damping follow the tangential spring of Eq. 5: k_r = kappa_r k_t and
 * gamma_r = eta_r A_t sqrt(R xi) (k_t = 4G/(2-nu) sqrt(R xi), or the JKR radius a under
 * classic JKR), so that they soften with Y as the rest of the law.
 * History: three slots, xi_r, with sign +1 on transfer: seen from the other atom both
 * w1 - w2 and e_n turn over, so v_r and xi_r do not.
 */
#ifndef POWDERPACK_ROLLING_SDS_H
#define POWDERPACK_ROLLING_SDS_H

#include <cmath>

namespace powderpack {
namespace rolling_sds {

constexpr int kHistorySlots = 3;       // xi_r
constexpr double kHistorySign = 1.0;   // v_r is the same seen from either atom

/* One step of the rolling resistance of a touching contact.
 *  r_eff_m    : R_eff (R at the floor);
 *  k_r, gamma_r : the spring (N/m) and dashpot (N s/m) of this step;
 *  fr_limit   : mu_r |F_n| (N);
 *  relrot     : w1 - w2 (rad/s);  n : e_n (unit, from 2 to 1);
 *  dt_s       : time step; 0 = the setup computation (xi_r not advanced);
 *  xi[3]      : the history, already turned into the tangent plane; updated;
 *  torque1[3] : out, the torque on particle 1 (N m); particle 2 takes minus it. */
inline void rolling_torque(double r_eff_m, double k_r, double gamma_r, double fr_limit,
                           const double relrot[3], const double n[3], double dt_s, double xi[3],
                           double torque1[3]) {
  const double vr[3] = {r_eff_m * (relrot[1] * n[2] - relrot[2] * n[1]),
                        r_eff_m * (relrot[2] * n[0] - relrot[0] * n[2]),
                        r_eff_m * (relrot[0] * n[1] - relrot[1] * n[0])};
  for (int k = 0; k < 3; k++) xi[k] += vr[k] * dt_s;
  double fr[3] = {-k_r * xi[0] - gamma_r * vr[0], -k_r * xi[1] - gamma_r * vr[1],
                  -k_r * xi[2] - gamma_r * vr[2]};
  const double magnitude = std::sqrt(fr[0] * fr[0] + fr[1] * fr[1] + fr[2] * fr[2]);
  if (magnitude > fr_limit) {
    const double scale = fr_limit / magnitude;
    const double inv_k = (k_r > 0.0) ? 1.0 / k_r : 0.0;
    // the slider: xi_r such that -k_r xi_r - gamma_r v_r is the capped F_r
    for (int k = 0; k < 3; k++) {
      fr[k] *= scale;
      xi[k] = -(fr[k] + gamma_r * vr[k]) * inv_k;
    }
  }
  torque1[0] = r_eff_m * (n[1] * fr[2] - n[2] * fr[1]);
  torque1[1] = r_eff_m * (n[2] * fr[0] - n[0] * fr[2]);
  torque1[2] = r_eff_m * (n[0] * fr[1] - n[1] * fr[0]);
}

}    // namespace rolling_sds
}    // namespace powderpack

#endif
