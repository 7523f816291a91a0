/* Registers pair_style powder, fix powder/history, fix powder/floor and fix powder/drag with
 * LAMMPS (`plugin load powderpack.so`).  The version string must equal the
 * version of the LAMMPS library that loads it ("22 Jul 2025"). */
#include "fix_powder_drag.h"
#include "fix_powder_floor.h"
#include "fix_powder_history.h"
#include "pair_powder.h"

#include "lammps.h"

using namespace LAMMPS_NS;

extern "C" {
typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);
typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;
typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *, void *, void *);
}

#ifndef POWDERPACK_LAMMPS_VERSION
#define POWDERPACK_LAMMPS_VERSION "22 Jul 2025"
#endif

static Pair *pair_powder_creator(LAMMPS *lmp) { return new PairPowder(lmp); }
static Fix *fix_history_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixPowderHistory(lmp, narg, arg);
}
static Fix *fix_floor_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixPowderFloor(lmp, narg, arg);
}
static Fix *fix_drag_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixPowderDrag(lmp, narg, arg);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto register_plugin = (lammpsplugin_regfunc) regfunc;
  lammpsplugin_t plugin;
  plugin.version = POWDERPACK_LAMMPS_VERSION;
  plugin.author = "powderpack developers";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "powder";
  plugin.info = "powderpack Hertz/Brilliantov + Cundall-Strack + JKR + Hamaker pair style";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &pair_powder_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "powder/history";
  plugin.info = "per-contact tangential history of pair_style powder";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fix_history_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "powder/floor";
  plugin.info = "frictional floor with the powder contact law";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fix_floor_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "powder/drag";
  plugin.info = "drag of still air (Stokes or Schiller-Naumann) on every sphere";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fix_drag_creator;
  (*register_plugin)(&plugin, lmp);
}
