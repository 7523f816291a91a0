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
  maxexchange = kSlots;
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
      for (int k = 0; k < kSlots; k++) zeta[k] = 0.0;
      continue;
    }
    double zeta_setup[kSlots];    // the setup force computation leaves the history untouched
    if (dt_history == 0.0) {
      for (int k = 0; k < kSlots; k++) zeta_setup[k] = zeta[k];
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
    const powderpack::ContactNormal normal = powderpack::contact_normal<powderpack::ContactKind::Wall>(c, state);
    powderpack::contact_tangential(c, state, normal, vt, dt_history, zeta, ft, &step);
    const double fn = normal.force.total;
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
    if (c.rolls) {    // the floor at rest: w1 - w2 = w1, e_n = +z, R_eff = R
      static constexpr double up[3] = {0.0, 0.0, 1.0};
      double *xi_roll = zeta + powderpack::kTangentialSlots;
      xi_roll[2] = 0.0;    // the floor's tangent plane never turns
      double roll[3];
      powderpack::contact_rolling(c, state, normal, omega[i], up, dt_history, xi_roll, roll);
      torque[i][0] += roll[0];
      torque[i][1] += roll[1];
      torque[i][2] += roll[2];
    }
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
  memory->grow(zeta_, nmax, kSlots, "powder/floor:zeta");
  for (int i = nmax_; i < nmax; i++) set_arrays(i);
  nmax_ = nmax;
}

void FixPowderFloor::copy_arrays(int i, int j, int)
{
  std::memcpy(zeta_[j], zeta_[i], kSlots * sizeof(double));
}

void FixPowderFloor::set_arrays(int i)
{
  for (int k = 0; k < kSlots; k++) zeta_[i][k] = 0.0;
}

int FixPowderFloor::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < kSlots; k++) buf[k] = zeta_[i][k];
  return kSlots;
}

int FixPowderFloor::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < kSlots; k++) zeta_[nlocal][k] = buf[k];
  return kSlots;
}

int FixPowderFloor::pack_restart(int i, double *buf)
{
  buf[0] = kSlots + 1;
  for (int k = 0; k < kSlots; k++) buf[k + 1] = zeta_[i][k];
  return kSlots + 1;
}

// a record of fewer slots (a file written without the rolling history) fills the rest with 0
void FixPowderFloor::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int stored = static_cast<int>(extra[nlocal][m]) - 1;
  m++;
  for (int k = 0; k < kSlots; k++) zeta_[nlocal][k] = (k < stored) ? extra[nlocal][m + k] : 0.0;
}

int FixPowderFloor::size_restart(int) { return kSlots + 1; }

int FixPowderFloor::maxsize_restart() { return kSlots + 1; }

double FixPowderFloor::memory_usage() { return kSlots * sizeof(double) * atom->nmax; }
