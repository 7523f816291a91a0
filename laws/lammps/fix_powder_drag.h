/* fix powder/drag: the drag of still air on every sphere of the group, against its own
 * velocity (analysis/model/drag.py is its NumPy twin):
 *
 *   F = -3 pi mu_a d f(Re) v,   Re = rho_a |v| d / mu_a,
 *   f = 1 (stokes) or 1 + 0.15 Re^0.687 (schiller-naumann).
 *
 *   fix ID group powder/drag stokes|schiller-naumann viscosity mu_a_pa_s density rho_a_kg_m3
 *
 * Drag only: buoyancy is the deposition's gravity, g (1 - rho_a / rho_p). The global
 * scalar is the sum of |F| over all atoms (N) at the last force computation.
 */
#ifdef FIX_CLASS
#else
#ifndef POWDERPACK_FIX_POWDER_DRAG_H
#define POWDERPACK_FIX_POWDER_DRAG_H

#include "fix.h"

namespace LAMMPS_NS {

class FixPowderDrag : public Fix {
 public:
  FixPowderDrag(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_scalar() override;

 private:
  bool schiller_naumann_ = false;
  double viscosity_ = -1.0;    // mu_a (Pa s)
  double density_ = -1.0;      // rho_a (kg/m^3)
  double force_sum_ = 0.0;     // this rank's sum of |F| (N)
};

}    // namespace LAMMPS_NS

#endif
#endif
