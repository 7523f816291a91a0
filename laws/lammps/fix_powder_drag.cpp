/* fix powder/drag -- see fix_powder_drag.h. */
#include "fix_powder_drag.h"

#include "atom.h"
#include "error.h"
#include "utils.h"

#include <cmath>
#include <mpi.h>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr double SN_COEFFICIENT = 0.15;    // Schiller-Naumann: f = 1 + 0.15 Re^0.687
constexpr double SN_EXPONENT = 0.687;
}    // namespace

FixPowderDrag::FixPowderDrag(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg < 4) error->all(FLERR, "fix powder/drag: stokes|schiller-naumann viscosity mu density rho");
  const std::string law = arg[3];
  if (law == "schiller-naumann") {
    schiller_naumann_ = true;
  } else if (law != "stokes") {
    error->all(FLERR, "fix powder/drag: unknown drag law '{}' (stokes or schiller-naumann)", law);
  }
  for (int iarg = 4; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg) error->all(FLERR, "fix powder/drag: keyword '{}' needs a value", key);
    const double value = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    if (key == "viscosity") {
      viscosity_ = value;
    } else if (key == "density") {
      density_ = value;
    } else {
      error->all(FLERR, "fix powder/drag: unknown keyword '{}' (viscosity, density)", key);
    }
  }
  if (!(viscosity_ > 0.0) || !(density_ > 0.0))
    error->all(FLERR, "fix powder/drag: viscosity and density must be given and positive");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  dynamic_group_allow = 1;
}

int FixPowderDrag::setmask() { return POST_FORCE; }

void FixPowderDrag::init()
{
  if (!atom->radius_flag) error->all(FLERR, "fix powder/drag requires atom_style sphere");
}

void FixPowderDrag::setup(int vflag) { post_force(vflag); }

void FixPowderDrag::post_force(int)
{
  double **v = atom->v;
  double **f = atom->f;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double stokes = 3.0 * M_PI * viscosity_;    // times d: the Stokes coefficient
  force_sum_ = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double speed = std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    if (speed == 0.0) continue;    // at rest: no drag
    const double d = 2.0 * radius[i];
    double c = stokes * d;
    if (schiller_naumann_) c *= 1.0 + SN_COEFFICIENT * std::pow(density_ * speed * d / viscosity_, SN_EXPONENT);
    f[i][0] -= c * v[i][0];
    f[i][1] -= c * v[i][1];
    f[i][2] -= c * v[i][2];
    force_sum_ += c * speed;
  }
}

double FixPowderDrag::compute_scalar()
{
  double all = 0.0;
  MPI_Allreduce(&force_sum_, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}
