/* fix powder/floor: a flat frictional floor z = zplane with the normal and
 * tangential laws of pair_style powder for R2, m2 -> infinity (STUDY.md item 5):
 * viscoelastic Hertz with the A_n damping of Eq. 2, Cundall-Strack friction of
 * Eq. 5, no attraction.  Material constants come from the powder pair style.
 *
 *   fix ID group powder/floor [zplane z_m]
 *
 * The tangential displacement of each atom against the floor is per-atom state
 * (exchange, sorting, restart).
 */
#ifdef FIX_CLASS
#else
#ifndef POWDERPACK_FIX_POWDER_FLOOR_H
#define POWDERPACK_FIX_POWDER_FLOOR_H

#include "fix.h"
#include "../law_constants.h"

namespace LAMMPS_NS {

class FixPowderFloor : public Fix {
 public:
  FixPowderFloor(class LAMMPS *, int, char **);
  ~FixPowderFloor() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;
  double compute_scalar() override;    // number of atoms touching the floor
  double compute_vector(int) override;    // spring energies (J), see the constructor

 private:
  double zplane_ = 0.0;
  // per atom: the tangential displacement (m), then the rolling history (rolling sds)
  static constexpr int kSlots = powderpack::kTangentialSlots + powderpack::rolling_sds::kHistorySlots;
  double **zeta_ = nullptr;
  int ncontact_ = 0;
  double stiffening_energy_j_ = 0.0;    // this rank's floor contacts, since creation
  double spring_energy_j_ = 0.0;        // held by them at the last force computation
  double slide_loss_j_ = 0.0;           // removed by sliding, since creation
  int nmax_ = 0;
  class PairPowder *pair_ = nullptr;
};

}    // namespace LAMMPS_NS

#endif
#endif
