/* pair_style powder -- see pair_powder.h. */
#include "pair_powder.h"

#include "fix_powder_history.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using powderpack::Adhesion;
using powderpack::NonContact;

static const char *kHistoryId = "POWDER_HISTORY";

PairPowder::PairPowder(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 0;
  one_coeff = 1;
  finitecutflag = 1;
  no_virial_fdotr_compute = 1;    // ghosts get no force (newton off list)
  law_ = powderpack::make_constants(material_);
}

PairPowder::~PairPowder()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
  if (history_ && modify->get_fix_by_id(kHistoryId)) modify->delete_fix(kHistoryId);
}

void PairPowder::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
}

// an engine setting beside the law's parameters: index 1 (once) computes a pair with a
// periodic image of an owned atom once, index 0 (twice) from both sides
static const char *const kGhostPairsNames[] = {"twice", "once"};
static const powderpack::Choices kGhostPairs{kGhostPairsNames, 2};

void PairPowder::settings(int narg, char **arg)
{
  powderpack::Material m;
  for (int iarg = 0; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    if (iarg + 1 >= narg) error->all(FLERR, "pair_style powder: keyword {} needs a value", key);
    const char *text = arg[iarg + 1];
    if (strcmp(key, "ghost_pairs") == 0) {
      ghost_pairs_once_ = (read_choice(key, kGhostPairs, text) == 1);
      continue;
    }
    const powderpack::Parameter *p = powderpack::find_parameter(key);
    if (!p)
      error->all(FLERR, "pair_style powder: unknown keyword '{}' (known: {}, ghost_pairs)", key,
                 powderpack::keyword_list());
    p->set(m, p->is_switch() ? read_choice(key, p->choices, text) : read_number(key, text));
  }
  if (const powderpack::Parameter *bad = powderpack::first_invalid(m))
    error->all(FLERR, "pair_style powder: parameter {} = {} {}", bad->keyword, bad->value(m),
               bad->range.text(m));
  if (const char *why = powderpack::invalid_combination(m)) error->all(FLERR, "pair_style powder: {}", why);
  material_ = m;
  law_ = powderpack::make_constants(m);
  history_width_ = powderpack::history_width(law_);
}

double PairPowder::read_number(const char *keyword, const char *text)
{
  if (!utils::is_double(text))
    error->all(FLERR, "pair_style powder: {} '{}' is not a number", keyword, text);
  return utils::numeric(FLERR, text, false, lmp);
}

int PairPowder::read_choice(const char *keyword, const powderpack::Choices &choices,
                            const char *text)
{
  const int k = choices.index_of(text);
  if (k < 0)
    error->all(FLERR, "pair_style powder: {} '{}' is not one of {}", keyword, text,
               choices.list());
  return k;
}

void PairPowder::coeff(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "pair_coeff for powder takes no parameters: pair_coeff * *");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  for (int i = ilo; i <= ihi; i++)
    for (int j = (jlo > i ? jlo : i); j <= jhi; j++) setflag[i][j] = 1;
}

void PairPowder::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "pair_style powder requires atom_style sphere");
  if (ghost_pairs_once_ && atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "pair_style powder ghost_pairs once needs an atom map "
               "(atom_modify map array), or use ghost_pairs twice");
  if (!comm->ghost_velocity)
    error->all(FLERR, "pair_style powder requires ghost velocities: comm_modify vel yes");
  // largest radius, for the ghost cut-off and the interaction range (radii do not change
  // in a deposition)
  double local_max = 0.0;
  for (int i = 0; i < atom->nlocal; i++) local_max = std::fmax(local_max, atom->radius[i]);
  MPI_Allreduce(&local_max, &max_radius_, 1, MPI_DOUBLE, MPI_MAX, world);
  law_.range_m = powderpack::interaction_range(powderpack::make_constants(material_), max_radius_);
  if (neighbor->skin <= law_.range_m)
    error->all(FLERR, "pair_style powder: neighbor skin {} m must exceed the interaction "
               "range {} m (D_max with the Hamaker force, the pull-off distance of the largest "
               "pair with classic JKR)", neighbor->skin, law_.range_m);

  neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_NEWTON_OFF);
  // the list is newton-off, so ghosts never get a force: with newton on LAMMPS would
  // still clear and reverse-communicate them every step (docs/performance.md)
  if (force->newton_pair && comm->me == 0)
    error->warning(FLERR, "pair_style powder uses a newton-off list: 'newton off' saves the "
                   "reverse communication of ghost forces, which are always zero");

  auto *fix = modify->get_fix_by_id(kHistoryId);
  if (!fix) fix = modify->add_fix(std::string(kHistoryId) + " all powder/history");
  history_ = dynamic_cast<FixPowderHistory *>(fix);
  if (!history_) error->all(FLERR, "fix ID {} is not a powder/history fix", kHistoryId);
  history_->set_pair(this);

  // the history is kept per partner atom: two contacts of one pair (directly and through
  // a periodic image) would share it, so say so if the box allows that
  const double reach = 2.0 * (2.0 * max_radius_ + law_.range_m);
  const double prd[3] = {domain->xprd, domain->yprd, domain->zprd};
  for (int d = 0; d < 3; d++)
    if (domain->periodicity[d] && prd[d] < reach && comm->me == 0)
      error->warning(FLERR, "pair_style powder: periodic box length {} m < 2 (d_max + range) = {} m: "
                     "a pair can touch directly and through a periodic image, and the two "
                     "contacts would share one tangential history", prd[d], reach);
}

double PairPowder::init_one(int, int)
{
  // a size list adds the skin (> range) itself; ghosts must cover two largest radii
  return 2.0 * max_radius_;
}

void *PairPowder::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "interaction_range") == 0) return (void *) &law_.range_m;
  return nullptr;
}

void PairPowder::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (!update->setupflag) history_->mark_dirty();
  // one loop per history layout: the width a compile-time constant, so that clearing and
  // copying a contact's history are a few stores (with a run-time width they become memset calls)
  if (law_.rolls) {
    if (law_.jkr_holds) compute_pairs<true, true, true>();
    else if (law_.adhesion == Adhesion::Jkr) compute_pairs<true, false, true>();
    else compute_pairs<false, false, true>();
  } else if (law_.jkr_holds) compute_pairs<true, true, false>();
  else if (law_.adhesion == Adhesion::Jkr) compute_pairs<true, false, false>();
  else compute_pairs<false, false, false>();
}

template <bool ClassicJkr, bool Holds, bool Rolls>
void PairPowder::compute_pairs()
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *radius = atom->radius;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double dt_history = update->setupflag ? 0.0 : update->dt;    // no history step in setup
  const powderpack::LawConstants &c = law_;
  const bool with_vdw = (c.noncontact == NonContact::Hamaker);
  constexpr bool classic_jkr = ClassicJkr;
  constexpr int rolling_at = powderpack::kTangentialSlots + (Holds ? powderpack::classic_jkr::kHistorySlots : 0);
  constexpr int width = rolling_at + (Rolls ? powderpack::rolling_sds::kHistorySlots : 0);
  // the springs' ledger of this computation, in locals: members written per contact
  // would be re-stored on every force update (they may alias the force arrays)
  powderpack::SpringLedger sums;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double radi = radius[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double *hist_i = history_->entry(i);

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double *zeta = hist_i + width * jj;    // may point to a setup copy below
      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radj = radius[j];
      const double radsum = radi + radj;
      const double cut = radsum + c.range_m;
      if (rsq >= cut * cut) {
        for (int k = 0; k < width; k++) zeta[k] = 0.0;
        continue;
      }
      // the atom that takes the reaction (see reaction_atom); a periodic image of an
      // owned atom is computed only from the side of the smaller tag, the other side's
      // entry staying 0
      const int owner = reaction_atom(i, j);
      if (owner != j && tag[i] > tag[j]) {
        for (int k = 0; k < width; k++) zeta[k] = 0.0;
        continue;
      }
      const double r = std::sqrt(rsq);
      const double rinv = 1.0 / r;
      const double n[3] = {delx * rinv, dely * rinv, delz * rinv};
      const double overlap = radsum - r;
      double fx, fy, fz;
      // classic JKR: touch at xi = 0, hold into tension down to xi_c (adhesion_jkr.h)
      bool touching = overlap > 0.0;
      double a0 = 0.0;    // the touch radius, for classic JKR
      if constexpr (Holds) {
        const double r_eff = radi * radj / radsum;
        a0 = powderpack::classic_jkr::touch_radius(c.jkr_q_prefactor, r_eff);
        touching = powderpack::classic_jkr::in_contact(
            zeta[3] != 0.0, overlap, powderpack::classic_jkr::separation_overlap(a0, r_eff));
      }

      if (!touching) {
        // separated but within range: Hamaker only (range is 0 without it)
        for (int k = 0; k < width; k++) zeta[k] = 0.0;
        if (!with_vdw) continue;
        const double fn = powderpack::hamaker_force(c, radi, radj, -overlap);
        fx = fn * n[0];
        fy = fn * n[1];
        fz = fn * n[2];
        f[i][0] += fx;
        f[i][1] += fy;
        f[i][2] += fz;
        if (owner < nlocal) {
          f[owner][0] -= fx;
          f[owner][1] -= fy;
          f[owner][2] -= fz;
        }
        if (evflag) ev_tally_xyz(i, owner, nlocal, 0, 0.0, 0.0, fx, fy, fz, delx, dely, delz);
        continue;
      }

      // touching: relative velocity of particle 1 (i) with respect to 2 (j)
      const double vr[3] = {v[i][0] - v[j][0], v[i][1] - v[j][1], v[i][2] - v[j][2]};
      const double vnn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
      const double r_eff = radi * radj / radsum;
      const double sqrt_r_eff = std::sqrt(r_eff);
      if constexpr (classic_jkr && !Holds) a0 = powderpack::classic_jkr::touch_radius(c.jkr_q_prefactor, r_eff);
      const powderpack::ContactState state{radi, radj, r_eff, sqrt_r_eff, a0, overlap, -vnn};
      constexpr auto kind = classic_jkr ? powderpack::ContactKind::ClassicJkrPair
                                        : powderpack::ContactKind::Pair;
      const powderpack::ContactNormal normal = powderpack::contact_normal<kind>(c, state);
      const powderpack::NormalForce &fn = normal.force;

      // contact-point velocity: v1 - v2 - (R1 w1 + R2 w2) x n, tangential part   (Eq. 5)
      const double wx = radi * omega[i][0] + radj * omega[j][0];
      const double wy = radi * omega[i][1] + radj * omega[j][1];
      const double wz = radi * omega[i][2] + radj * omega[j][2];
      double vt[3] = {vr[0] - vnn * n[0] - (wy * n[2] - wz * n[1]),
                      vr[1] - vnn * n[1] - (wz * n[0] - wx * n[2]),
                      vr[2] - vnn * n[2] - (wx * n[1] - wy * n[0])};
      // the setup force computation (dt_history = 0) must leave the history untouched
      double zeta_setup[width];
      if (dt_history == 0.0) {
        for (int k = 0; k < width; k++) zeta_setup[k] = zeta[k];
        zeta = zeta_setup;
      }
      if constexpr (Holds) zeta[3] = 1.0;
      powderpack::project_to_tangent_plane(n, zeta);
      double ft[3];
      powderpack::SpringLedger step;
      powderpack::contact_tangential(c, state, normal, vt, dt_history, zeta, ft, &step);
      // a pair computed from both sides (a ghost owned elsewhere) counts half each time
      const double share = (j < nlocal || owner != j) ? 1.0 : 0.5;
      if (dt_history > 0.0) {
        sums.gained += share * step.gained;
        sums.slide_loss += share * step.slide_loss;
      }
      sums.held += share * step.held;

      fx = fn.total * n[0] + ft[0];
      fy = fn.total * n[1] + ft[1];
      fz = fn.total * n[2] + ft[2];
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
      // torque on 1: (-R1 n) x Ft; on 2: (R2 n) x (-Ft) = -R2 n x Ft
      const double nxft[3] = {n[1] * ft[2] - n[2] * ft[1], n[2] * ft[0] - n[0] * ft[2],
                              n[0] * ft[1] - n[1] * ft[0]};
      torque[i][0] -= radi * nxft[0];
      torque[i][1] -= radi * nxft[1];
      torque[i][2] -= radi * nxft[2];
      double roll[3] = {0.0, 0.0, 0.0};    // the rolling torque on 1; on 2 its opposite
      if constexpr (Rolls) {
        const double relrot[3] = {omega[i][0] - omega[j][0], omega[i][1] - omega[j][1],
                                  omega[i][2] - omega[j][2]};
        double *xi_roll = zeta + rolling_at;
        powderpack::project_to_tangent_plane(n, xi_roll);
        powderpack::contact_rolling(c, state, normal, relrot, n, dt_history, xi_roll, roll);
        torque[i][0] += roll[0];
        torque[i][1] += roll[1];
        torque[i][2] += roll[2];
      }
      if (owner < nlocal) {
        f[owner][0] -= fx;
        f[owner][1] -= fy;
        f[owner][2] -= fz;
        torque[owner][0] -= radj * nxft[0];
        torque[owner][1] -= radj * nxft[1];
        torque[owner][2] -= radj * nxft[2];
        if constexpr (Rolls) {
          torque[owner][0] -= roll[0];
          torque[owner][1] -= roll[1];
          torque[owner][2] -= roll[2];
        }
      }
      if (evflag) ev_tally_xyz(i, owner, nlocal, 0, 0.0, 0.0, fx, fy, fz, delx, dely, delz);
    }
  }
  stiffening_energy_j_ += sums.gained;
  slide_loss_j_ += sums.slide_loss;
  spring_energy_j_ = sums.held;
}
