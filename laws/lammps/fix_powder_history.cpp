/* fix powder/history -- see fix_powder_history.h. */
#include "fix_powder_history.h"

#include "pair_powder.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "output.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// tags travel in double buffers; tagint (int or int64) fits exactly below 2^53
inline double tag_to_double(tagint t) { return static_cast<double>(t); }
inline tagint double_to_tag(double d) { return static_cast<tagint>(std::llround(d)); }
}    // namespace

FixPowderHistory::FixPowderHistory(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg != 3) error->all(FLERR, "fix powder/history takes no arguments");
  restart_peratom = 1;
  force_reneighbor = 1;
  next_reneighbor = -1;
  maxexchange = 1;
  maxexchange_dynamic = 1;
  create_attribute = 1;
  scalar_flag = 1;    // sum of |zeta| over the per-atom records (m), for checks
  extscalar = 0;
  // the pair's tangential springs, all ranks (J; a diagnostic): [1] energy gained from
  // stiffness changes at a fixed history, [2] elastic energy held now (k_t |zeta|^2 / 2, or
  // |F_s|^2 / (2 k_t) in the incremental form, summed),
  // [3] energy removed by truncation when sliding; [1] - [2] - [3] is the net work the
  // springs have done on the particles, which cannot be positive for a conservative spring
  vector_flag = 1;
  size_vector = 3;
  extvector = 0;
  // the history width is the pair style's: known before any restart record is read
  if (auto *pair = dynamic_cast<PairPowder *>(force->pair_match("powder", 1))) set_width(*pair);
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixPowderHistory::~FixPowderHistory()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
}

int FixPowderHistory::setmask()
{
  return PRE_EXCHANGE | POST_NEIGHBOR | POST_INTEGRATE | END_OF_STEP | POST_RUN;
}

void FixPowderHistory::init()
{
  if (!pair_) error->all(FLERR, "fix powder/history needs pair_style powder");
  margin_ = neighbor->skin - pair_->interaction_range();
  set_width(*pair_);
}

void FixPowderHistory::set_width(const PairPowder &pair)
{
  const int width = pair.history_width();
  if (width > kMaxWidth) error->all(FLERR, "fix powder/history: history width {} > {}", width, kMaxWidth);
  width_ = width;
  for (int k = 0; k < width_; k++) sign_[k] = powderpack::history_sign(pair.constants(), k);
}

/* ---- moving history between neighbour entries and per-atom records ------- */

void FixPowderHistory::entries_to_records()
{
  if (!entries_valid_ || !dirty_) return;
  dirty_ = false;
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  for (int i = 0; i < nlocal; i++) records_[i].clear();
  NeighList *list = pair_->neighbor_list();
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const double *z = entry(i);
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const double *zj = z + width_ * jj;
      bool contact = false;
      for (int k = 0; k < width_; k++) contact = contact || zj[k] != 0.0;
      if (!contact) continue;
      const int j = jlist[jj] & NEIGHMASK;
      Record r{tag[j], {}};
      std::memcpy(r.values, zj, width_ * sizeof(double));
      records_[i].push_back(r);
      // an owned partner gets the mirrored record (each slot with its sign on transfer);
      // so does the owned atom of a periodic image under ghost_pairs once (its own entry
      // of the pair stays 0); the owner of any other ghost keeps its own record
      const int partner = pair_->reaction_atom(i, j);
      if (partner < nlocal) {
        Record mirrored{tag[i], {}};
        for (int k = 0; k < width_; k++) mirrored.values[k] = sign_[k] * zj[k];
        records_[partner].push_back(mirrored);
      }
    }
  }
  update_maxexchange();
}

void FixPowderHistory::records_to_entries()
{
  NeighList *list = pair_->neighbor_list();
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  first_.assign(nlocal > 0 ? nlocal : 1, 0);
  bigint total = 0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    first_[i] = total;
    total += list->numneigh[i];
  }
  zeta_.assign(width_ * (total > 0 ? total : 1), 0.0);
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const std::vector<Record> &rec = records_[i];
    if (rec.empty()) continue;
    const int *jlist = list->firstneigh[i];
    double *z = entry(i);
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const tagint tj = tag[jlist[jj] & NEIGHMASK];
      for (const Record &r : rec) {
        if (r.partner == tj) {
          std::memcpy(z + width_ * jj, r.values, width_ * sizeof(double));
          break;
        }
      }
    }
  }
  entries_valid_ = true;
  dirty_ = false;

  // reference positions for the displacement trigger
  double **x = atom->x;
  x_at_build_.resize(3 * (nlocal > 0 ? nlocal : 1));
  for (int i = 0; i < nlocal; i++) std::memcpy(&x_at_build_[3 * i], x[i], 3 * sizeof(double));
}

void FixPowderHistory::update_maxexchange()
{
  size_t nmax = 0;
  for (int i = 0; i < atom->nlocal; i++) nmax = std::max(nmax, records_[i].size());
  maxexchange = 1 + (1 + width_) * static_cast<int>(nmax);
}

double FixPowderHistory::compute_scalar()
{
  if (entries_valid_) entries_to_records();
  double sum = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    for (const Record &r : records_[i])
      sum += std::sqrt(r.values[0] * r.values[0] + r.values[1] * r.values[1] + r.values[2] * r.values[2]);
  double all = 0.0;
  MPI_Allreduce(&sum, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

double FixPowderHistory::compute_vector(int k)
{
  double local = 0.0, all = 0.0;
  if (pair_)
    local = (k == 0) ? pair_->stiffening_energy_local()
          : (k == 1) ? pair_->spring_energy_local() : pair_->slide_loss_local();
  MPI_Allreduce(&local, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

/* ---- hooks ---------------------------------------------------------------- */

void FixPowderHistory::setup_pre_exchange()
{
  // the records are current (post_run saved the previous run's entries); commands
  // between runs may have renumbered atoms, so the old entries are not used again
  entries_valid_ = false;
  update_maxexchange();
}

void FixPowderHistory::pre_exchange()
{
  entries_to_records();
  entries_valid_ = false;
}

void FixPowderHistory::setup_post_neighbor() { records_to_entries(); }

void FixPowderHistory::post_neighbor() { records_to_entries(); }

void FixPowderHistory::post_integrate()
{
  // rebuild before a pair not in the list (r > R1 + R2 + skin at the build) can come
  // within the interaction range: both atoms moving d_max gives 2 d_max < skin - range.
  // With range 0 (none, jkr) that is LAMMPS's own skin/2 check, if it runs every step.
  if (margin_ >= neighbor->skin && neighbor->every == 1 && neighbor->delay == 0 &&
      neighbor->dist_check)
    return;
  double **x = atom->x;
  double dmax2 = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    const double dx = x[i][0] - x_at_build_[3 * i];
    const double dy = x[i][1] - x_at_build_[3 * i + 1];
    const double dz = x[i][2] - x_at_build_[3 * i + 2];
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 > dmax2) dmax2 = d2;    // no libm fmax call in the per-step loop
  }
  double all = 0.0;
  MPI_Allreduce(&dmax2, &all, 1, MPI_DOUBLE, MPI_MAX, world);
  if (2.0 * std::sqrt(all) >= margin_) next_reneighbor = update->ntimestep;
}

void FixPowderHistory::end_of_step()
{
  // a restart file written at the end of this step must carry this step's history
  if (output->restart_flag && output->next_restart == update->ntimestep) entries_to_records();
}

void FixPowderHistory::post_run()
{
  // entries stay valid for a following "run N pre no" (no re-neighbouring in its setup)
  entries_to_records();
}

/* ---- per-atom arrays ------------------------------------------------------ */

void FixPowderHistory::grow_arrays(int nmax)
{
  records_.resize(nmax);
}

void FixPowderHistory::copy_arrays(int i, int j, int)
{
  records_[j] = records_[i];
}

void FixPowderHistory::set_arrays(int i)
{
  records_[i].clear();
}

// one atom's records as [n, (partner, width values) x n], for migration and restart alike
int FixPowderHistory::pack_records(int i, double *buf) const
{
  int m = 0;
  buf[m++] = static_cast<double>(records_[i].size());
  for (const Record &r : records_[i]) {
    buf[m++] = tag_to_double(r.partner);
    for (int k = 0; k < width_; k++) buf[m++] = r.values[k];
  }
  return m;
}

// records written with `stored` values each: the first min(stored, width) are kept, the
// rest start at 0 (a restart file of another history width still reads)
int FixPowderHistory::unpack_records(int i, const double *buf, int stored)
{
  int m = 0;
  const int n = static_cast<int>(buf[m++]);
  records_[i].clear();
  for (int k = 0; k < n; k++) {
    Record r{double_to_tag(buf[m]), {}};
    for (int s = 0; s < stored && s < width_; s++) r.values[s] = buf[m + 1 + s];
    m += 1 + stored;
    records_[i].push_back(r);
  }
  return m;
}

int FixPowderHistory::pack_exchange(int i, double *buf) { return pack_records(i, buf); }

int FixPowderHistory::unpack_exchange(int nlocal, double *buf)
{
  if (static_cast<int>(records_.size()) <= nlocal) records_.resize(nlocal + 1);
  return unpack_records(nlocal, buf, width_);
}

int FixPowderHistory::pack_restart(int i, double *buf)
{
  // buf[0] = number of values including itself (LAMMPS restart convention)
  const int m = 1 + pack_records(i, buf + 1);
  buf[0] = m;
  return m;
}

void FixPowderHistory::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  // [size, n, (partner, values) x n]: the width the file was written with follows
  const double *buf = extra[nlocal] + m;
  const int n = static_cast<int>(buf[1]);
  const int stored = (n > 0) ? (static_cast<int>(buf[0]) - 2) / n - 1 : width_;
  unpack_records(nlocal, buf + 1, stored);
}

int FixPowderHistory::size_restart(int i)
{
  return 2 + (1 + width_) * static_cast<int>(records_[i].size());
}

int FixPowderHistory::maxsize_restart()
{
  int nmax = 0;
  for (int i = 0; i < atom->nlocal; i++) nmax = std::max(nmax, static_cast<int>(records_[i].size()));
  int all = 0;
  MPI_Allreduce(&nmax, &all, 1, MPI_INT, MPI_MAX, world);
  return 2 + (1 + width_) * all;
}

double FixPowderHistory::memory_usage()
{
  double bytes = sizeof(double) * (zeta_.capacity() + x_at_build_.capacity());
  bytes += sizeof(bigint) * first_.capacity();
  for (const auto &r : records_) bytes += sizeof(Record) * r.capacity();
  return bytes;
}
