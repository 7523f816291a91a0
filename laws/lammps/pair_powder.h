/* pair_style powder: the powderpack JKR + Hamaker law (STUDY.md Eqs. 2-10) for
 * LAMMPS atom_style sphere.  The physics lives in ../powder_law.h; this class only
 * walks the neighbour list, keeps the per-contact tangential displacement (through
 * FixPowderHistory) and applies forces and torques.
 *
 *   pair_style powder [keyword value] ... [ghost_pairs once|twice]
 *   pair_coeff * *
 *
 * The keywords, their ranges and choices are the table of ../powder_parameters.h (SI
 * units); a keyword left out keeps its default.
 *
 * One material for all atom types.  Uses a half, size-based, newton-off neighbour
 * list: a pair across a processor (or periodic) boundary is computed on both sides,
 * each side updating only its own atom, so the contact history needs no reverse
 * communication.  ghost_pairs once (default): when the ghost's own atom is owned by
 * this rank too (a periodic image), the pair is computed once, by the atom with the
 * smaller tag, and the reaction goes straight to the owned atom (no reverse
 * communication either); ghost_pairs twice computes it from both sides.  The neighbour
 * skin must exceed the interaction range (D_max for
 * jkr+vdw); FixPowderHistory forces a rebuild before any pair can travel through
 * the remaining margin.
 */
#ifdef PAIR_CLASS
#else
#ifndef POWDERPACK_PAIR_POWDER_H
#define POWDERPACK_PAIR_POWDER_H

#include "atom.h"
#include "pair.h"
#include "../contact.h"
#include "../powder_law.h"
#include "../powder_parameters.h"

namespace LAMMPS_NS {

class FixPowderHistory;

class PairPowder : public Pair {
 public:
  PairPowder(class LAMMPS *);
  ~PairPowder() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void *extract(const char *, int &) override;

  const powderpack::Material &material() const { return material_; }
  const powderpack::LawConstants &constants() const { return law_; }
  double interaction_range() const { return law_.range_m; }
  // history doubles per contact (powder_law.h history_width), at most kMaxHistory
  int history_width() const { return history_width_; }
  static constexpr int kMaxHistory = 8;
  // the atom that takes the reaction of pair (i, j): j itself, except under ghost_pairs
  // once when j is a periodic image of another atom owned by this rank -- then that atom
  int reaction_atom(int i, int j) const
  {
    if (!ghost_pairs_once_ || j < atom->nlocal) return j;
    const int k = atom->map(atom->tag[j]);
    return (k >= 0 && k < atom->nlocal && k != i) ? k : j;
  }
  NeighList *neighbor_list() const { return list; }
  // energy the tangential springs of this rank's contacts gained from stiffness changes
  // at fixed zeta since the pair style was created (J; powder_law.h
  // spring_stiffening_energy); FixPowderHistory sums it over ranks
  double stiffening_energy_local() const { return stiffening_energy_j_; }
  // elastic energy now held by those springs, sum of k_t |zeta|^2 / 2 (J)
  double spring_energy_local() const { return spring_energy_j_; }
  // and the spring energy removed by truncation when contacts slide, since creation (J)
  double slide_loss_local() const { return slide_loss_j_; }

 protected:
  powderpack::Material material_;
  powderpack::LawConstants law_;
  FixPowderHistory *history_ = nullptr;
  double max_radius_ = 0.0;
  bool ghost_pairs_once_ = true;
  int history_width_ = 3;
  double stiffening_energy_j_ = 0.0;
  double spring_energy_j_ = 0.0;    // of the last force computation
  double slide_loss_j_ = 0.0;
  void allocate();
  // the pair loop: classic JKR or not, and whether its contacts hold into tension (then
  // the history carries the touching flag)
  template <bool ClassicJkr, bool Holds, bool Rolls> void compute_pairs();
  // the value of `text`, or an error naming `keyword`
  double read_number(const char *keyword, const char *text);
  int read_choice(const char *keyword, const powderpack::Choices &choices, const char *text);
};

}    // namespace LAMMPS_NS

#endif
#endif
