/* fix powder/history: per-contact tangential displacement for pair_style powder.
 * Created by the pair style (ID POWDER_HISTORY); not for direct use.
 *
 * During a run the history of each contact (powder_law.h history_width doubles: the
 * tangential displacement, then the adhesion's slots) lives beside the neighbour-list
 * entry (entry k of atom i: entry(i)[w k .. w k + w - 1]).  Before atoms migrate
 * (pre_exchange), at restart steps and at the end of a run it is copied into
 * per-atom partner records (partner tag + zeta), which travel with the atom
 * (exchange), survive sorting (copy_arrays) and are written to restart files.
 * After every neighbour-list build the entries are filled again from the records.
 * Both atoms of an owned/owned pair get a record (the second with each slot times its
 * sign on transfer, powder_law.h history_sign: -zeta, the same flags); a pair
 * with a ghost is recorded by each owner for its own atom (newton off).
 *
 * It also forces a rebuild when an atom has moved far enough that a pair outside
 * the list could come within the interaction range (skin - range margin).
 */
#ifdef FIX_CLASS
#else
#ifndef POWDERPACK_FIX_POWDER_HISTORY_H
#define POWDERPACK_FIX_POWDER_HISTORY_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class PairPowder;

class FixPowderHistory : public Fix {
 public:
  FixPowderHistory(class LAMMPS *, int, char **);
  ~FixPowderHistory() override;
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void post_integrate() override;
  void end_of_step() override;
  void post_run() override;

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
  double compute_scalar() override;
  double compute_vector(int) override;

  void set_pair(PairPowder *p) { pair_ = p; }
  // history of the neighbour entries of local atom i (history_width doubles per entry)
  double *entry(int i) { return zeta_.data() + width_ * first_[i]; }
  // called by the pair style once per force computation: entries are newer than records
  void mark_dirty() { dirty_ = true; }

 private:
  static constexpr int kMaxWidth = 8;    // PairPowder::kMaxHistory
  struct Record {
    tagint partner;
    double values[kMaxWidth];
  };
  PairPowder *pair_ = nullptr;
  std::vector<std::vector<Record>> records_;    // per local atom
  std::vector<double> zeta_;                     // per neighbour entry
  std::vector<bigint> first_;                    // first entry of atom i
  std::vector<double> x_at_build_;               // positions at last build
  bool entries_valid_ = false;
  bool dirty_ = false;
  double margin_ = 0.0;
  int width_ = 3;
  double sign_[kMaxWidth] = {};

  void entries_to_records();
  void records_to_entries();
  int pack_records(int i, double *buf) const;
  int unpack_records(int i, const double *buf, int stored);
  void update_maxexchange();
  void set_width(const PairPowder &pair);    // its history width and each slot's sign
};

}    // namespace LAMMPS_NS

#endif
#endif
