/* tangential.h -- the tangential aspect: the modified Cundall-Strack spring of docs/study.md Eq. 5
 * in its two forms (displacement, incremental), the Coulomb cap, the springs' energy
 * ledger and the turn of the history into the tangent plane; three history slots, each
 * with sign -1 on transfer.  Engine-free, SI units.
 */
#ifndef POWDERPACK_TANGENTIAL_H
#define POWDERPACK_TANGENTIAL_H

#include "law_constants.h"

namespace powderpack {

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

}    // namespace powderpack

#endif
