/* adhesion_dmt.h -- DMT (Derjaguin, Muller & Toporov 1975) as a contact-adhesion
 * sub-model, as LAMMPS `pair_style granular ... dmt` writes it: the Hertz force (Eq. 2 with
 * its damping) plus a constant attraction -4 pi gamma R (= -2 pi w R, w = 2 gamma) while the
 * surfaces overlap.  Engine-free plain functions, SI units; docs/model.md, "DMT".
 * Touch and separation at xi = 0 (no hysteresis; the force jumps by 4 pi gamma R there),
 * pull-off force 4 pi gamma R, interaction range 0, no history slots.  Friction cap
 * mu |F_ne + 2 F_po| with F_ne the Hertz force less 4 pi gamma R and F_po = 4 pi gamma R.
 */
#ifndef POWDERPACK_ADHESION_DMT_H
#define POWDERPACK_ADHESION_DMT_H

namespace powderpack {
namespace dmt {

constexpr double kPi = 3.14159265358979323846;
constexpr int kHistorySlots = 0;

/* Pull-off force 4 pi gamma R (N, > 0); the adhesive force is its negative. */
inline double pulloff_force(double surface_energy_j_m2, double r_eff_m) {
  return 4.0 * kPi * surface_energy_j_m2 * r_eff_m;
}

}    // namespace dmt
}    // namespace powderpack

#endif
