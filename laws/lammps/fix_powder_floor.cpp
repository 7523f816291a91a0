/* fix powder/floor -- see fix_powder_floor.h. */
#include "fix_powder_floor.h"

#include "pair_powder.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

FixPowderFloor::FixPowderFloor(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  int iarg = 3;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (key == "zplane" && iarg + 1 < narg) {
      zplane_ = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else {
      error->all(FLERR, "fix powder/floor: unknown keyword '{}' (zplane z_m)", key);
    }
  }
  restart_peratom = 1;
  create_attribute = 1;
  scalar_flag = 1;
  extscalar = 0;
  vector_flag = 1;    // the floor contacts' tangential springs, as fix powder/history's
  size_vector = 3;    // vector for the pair: gained from stiffness changes, held now,
  extvector = 0;      // removed by sliding (J, all ranks; a diagnostic)
  maxexchange = 3;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixPowderFloor::~FixPowderFloor()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(zeta_);
}

int FixPowderFloor::setmask() { return POST_FORCE; }

void FixPowderFloor::init()
{
  pair_ = dynamic_cast<PairPowder *>(force->pair_match("powder", 1));
  if (!pair_) error->all(FLERR, "fix powder/floor takes its material from pair_style powder");
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "fix powder/floor requires atom_style sphere");
}

void FixPowderFloor::setup(int vflag) { post_force(vflag); }

void FixPowderFloor::post_force(int)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double dt_history = update->setupflag ? 0.0 : update->dt;
  const powderpack::LawConstants &c = pair_->constants();
  ncontact_ = 0;
  powderpack::SpringLedger sums;    // in locals, as in the pair style

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double rad = radius[i];
    const double overlap = rad - (x[i][2] - zplane_);
    double *zeta = zeta_[i];
    if (overlap <= 0.0) {
      zeta[0] = zeta[1] = zeta[2] = 0.0;
      continue;
    }
    double zeta_setup[3];    // the setup force computation leaves the history untouched
    if (dt_history == 0.0) {
      zeta_setup[0] = zeta[0];
      zeta_setup[1] = zeta[1];
      zeta_setup[2] = zeta[2];
      zeta = zeta_setup;
    }
    ncontact_++;
    // R2, m2 -> infinity: R_eff = R; e_n = +z; no attraction at the floor (item 5)
    // contact point at -R e_z: v_c = v + w x (-R e_z) = (vx - R wy, vy + R wx, vz)
    double vt[3] = {v[i][0] - rad * omega[i][1], v[i][1] + rad * omega[i][0], 0.0};
    zeta[2] = 0.0;    // the floor's tangent plane never turns
    double ft[3];
    powderpack::SpringLedger step;
    const powderpack::ContactState state{rad, 0.0, rad, std::sqrt(rad), 0.0, overlap, -v[i][2]};
    const double fn = powderpack::contact_step<powderpack::ContactKind::Wall>(
                          c, state, vt, dt_history, zeta, ft, &step).total;
    if (dt_history > 0.0) {
      sums.gained += step.gained;
      sums.slide_loss += step.slide_loss;
    }
    sums.held += step.held;
    f[i][0] += ft[0];
    f[i][1] += ft[1];
    f[i][2] += fn;
    // torque = (-R e_z) x Ft = (R Fty, -R Ftx, 0)
    torque[i][0] += rad * ft[1];
    torque[i][1] -= rad * ft[0];
  }
  stiffening_energy_j_ += sums.gained;
  slide_loss_j_ += sums.slide_loss;
  spring_energy_j_ = sums.held;
}

double FixPowderFloor::compute_scalar()
{
  double local = ncontact_, all = 0.0;
  MPI_Allreduce(&local, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

double FixPowderFloor::compute_vector(int k)
{
  double local = (k == 0) ? stiffening_energy_j_ : (k == 1) ? spring_energy_j_ : slide_loss_j_;
  double all = 0.0;
  MPI_Allreduce(&local, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

void FixPowderFloor::grow_arrays(int nmax)
{
  memory->grow(zeta_, nmax, 3, "powder/floor:zeta");
  for (int i = nmax_; i < nmax; i++) zeta_[i][0] = zeta_[i][1] = zeta_[i][2] = 0.0;
  nmax_ = nmax;
}

void FixPowderFloor::copy_arrays(int i, int j, int)
{
  std::memcpy(zeta_[j], zeta_[i], 3 * sizeof(double));
}

void FixPowderFloor::set_arrays(int i) { zeta_[i][0] = zeta_[i][1] = zeta_[i][2] = 0.0; }

int FixPowderFloor::pack_exchange(int i, double *buf)
{
  buf[0] = zeta_[i][0];
  buf[1] = zeta_[i][1];
  buf[2] = zeta_[i][2];
  return 3;
}

int FixPowderFloor::unpack_exchange(int nlocal, double *buf)
{
  zeta_[nlocal][0] = buf[0];
  zeta_[nlocal][1] = buf[1];
  zeta_[nlocal][2] = buf[2];
  return 3;
}

int FixPowderFloor::pack_restart(int i, double *buf)
{
  buf[0] = 4;
  buf[1] = zeta_[i][0];
  buf[2] = zeta_[i][1];
  buf[3] = zeta_[i][2];
  return 4;
}

void FixPowderFloor::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  zeta_[nlocal][0] = extra[nlocal][m++];
  zeta_[nlocal][1] = extra[nlocal][m++];
  zeta_[nlocal][2] = extra[nlocal][m++];
}

int FixPowderFloor::size_restart(int) { return 4; }

int FixPowderFloor::maxsize_restart() { return 4; }

double FixPowderFloor::memory_usage() { return 3.0 * sizeof(double) * atom->nmax; }
