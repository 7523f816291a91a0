/* C ABI over powder_law.h, so that tests can call the engine-free C++ law from
 * Python (ctypes) without LAMMPS.  params[] = {Y, nu, mu, gamma, A_H, D_min, D_max,
 * A_n, model (0 none, 1 jkr, 2 jkr+vdw), tension_damping (0 allow, 1 clip),
 * friction_normal (0 ve, 1 total), tangential_form (0 displacement, 1 incremental),
 * vdw_contact (0 on, 1 off)}. */
#include "powder_law.h"

using namespace powderpack;

static LawConstants constants_from(const double *p)
{
  Material m;
  m.youngs_pa = p[0];
  m.poisson = p[1];
  m.friction = p[2];
  m.surface_energy_j_m2 = p[3];
  m.hamaker_j = p[4];
  m.d_min_m = p[5];
  m.d_max_m = p[6];
  m.damping_time_s = p[7];
  m.model = static_cast<Model>(static_cast<int>(p[8]));
  m.tension_damping = static_cast<TensionDamping>(static_cast<int>(p[9]));
  m.friction_normal = static_cast<FrictionNormal>(static_cast<int>(p[10]));
  m.tangential_form = static_cast<TangentialForm>(static_cast<int>(p[11]));
  m.vdw_contact = static_cast<VdwContact>(static_cast<int>(p[12]));
  return make_constants(m);
}

extern "C" {

/* normal force on particle 1 along e_n (positive repulsive) at separation h[k] */
void pp_normal_force(const double *params, int n, const double *r1, const double *r2,
                     const double *h, const double *overlap_rate, double *out)
{
  const LawConstants c = constants_from(params);
  for (int k = 0; k < n; k++) {
    const double r_eff = r1[k] * r2[k] / (r1[k] + r2[k]);
    out[k] = normal_force(c, r1[k], r2[k], r_eff, std::sqrt(r_eff), -h[k], overlap_rate[k]).total;
  }
}

void pp_jkr_contact_radius(const double *params, int n, const double *r_eff,
                           const double *overlap, double *out)
{
  const LawConstants c = constants_from(params);
  for (int k = 0; k < n; k++)
    out[k] = jkr_contact_radius(c.jkr_q_prefactor * r_eff[k] * r_eff[k], r_eff[k], overlap[k]);
}

void pp_hamaker_force(const double *params, int n, const double *r1, const double *r2,
                      const double *h, double *out)
{
  const LawConstants c = constants_from(params);
  for (int k = 0; k < n; k++) out[k] = hamaker_force(c, r1[k], r2[k], h[k]);
}

/* one tangential step (tangential_step) for each of n contacts: vt, hist (in/out), ft
 * (out): 3n doubles; ledger (out): 3n doubles, gained, slide_loss, held per contact;
 * sliding (out): 1 if the contact slides */
void pp_tangential_step(const double *params, int n, const double *r_eff, const double *overlap,
                        const double *overlap_rate, const double *fn_cap, const double *vt,
                        double dt, double *hist, double *ft, double *ledger, int *sliding)
{
  const LawConstants c = constants_from(params);
  for (int k = 0; k < n; k++) {
    SpringLedger l;
    sliding[k] = tangential_step(c, std::sqrt(r_eff[k]), std::sqrt(r_eff[k] * overlap[k]), overlap[k],
                                 overlap_rate[k], fn_cap[k], vt + 3 * k, dt, hist + 3 * k,
                                 ft + 3 * k, &l);
    ledger[3 * k] = l.gained;
    ledger[3 * k + 1] = l.slide_loss;
    ledger[3 * k + 2] = l.held;
  }
}

/* the spring stiffening energy of one step (J), see powder_law.h */
double pp_spring_stiffening_energy(const double *params, double r_eff, double overlap,
                                   double overlap_rate, double dt, double zeta2)
{
  return spring_stiffening_energy(constants_from(params), std::sqrt(r_eff), overlap,
                                  overlap_rate, dt, zeta2);
}

double pp_collision_time(const double *params, double m_eff, double r_eff, double v)
{
  return collision_time(constants_from(params), m_eff, r_eff, v);
}

const char *pp_invalid_parameter(const double *params)
{
  Material m;
  m.youngs_pa = params[0];
  m.poisson = params[1];
  m.friction = params[2];
  m.surface_energy_j_m2 = params[3];
  m.hamaker_j = params[4];
  m.d_min_m = params[5];
  m.d_max_m = params[6];
  m.damping_time_s = params[7];
  return invalid_parameter(m);
}
}
