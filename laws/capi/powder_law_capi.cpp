/* C ABI over powder_law.h, so that tests can call the engine-free C++ law from
 * Python (ctypes) without LAMMPS.  params[] holds the parameters of powder_parameters.h
 * in its order, a switch as the index of its choice; pp_parameter_table describes them. */
#include "powder_law.h"
#include "powder_parameters.h"

#include <string>

using namespace powderpack;

static Material material_from(const double *params)
{
  Material m;
  for (int k = 0; k < kParameterCount; k++) kParameters[k].set(m, params[k]);
  return m;
}

static LawConstants constants_from(const double *params)
{
  return make_constants(material_from(params));
}

static std::string json_text(const char *s) { return std::string("\"") + s + "\""; }

static std::string json_number(double x)
{
  return std::isfinite(x) ? number_text(x) : std::string("null");
}

/* {"keyword": ..., "default": ..., "choices": [...]} or, for a number, its range */
static std::string parameter_json(const Parameter &p, const Material &defaults)
{
  std::string out = "{\"keyword\": " + json_text(p.keyword) + ", \"default\": ";
  if (p.is_switch()) {
    out += json_text(p.choices.names[p.get_choice(defaults)]) + ", \"choices\": [";
    for (int k = 0; k < p.choices.count; k++) out += (k ? ", " : "") + json_text(p.choices.names[k]);
    return out + "]}";
  }
  const Range &r = p.range;
  return out + json_number(defaults.*p.number) + ", \"low\": " + json_number(r.low) +
         ", \"low_inclusive\": " + (r.low_inclusive ? "true" : "false") +
         ", \"high\": " + json_number(r.high) +
         ", \"above\": " + (r.above_keyword ? json_text(r.above_keyword) : "null") + "}";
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

/* F_po/(pi gamma R_eff) of the law's contact adhesion, as the cap `pulloff` uses it */
double pp_pulloff_scale(const double *params)
{
  Material m = material_from(params);
  m.friction_normal = FrictionNormal::Pulloff;
  return make_constants(m).pulloff_scale;
}

/* the keyword of the first parameter outside its range, or why the switches make no
 * sense together, or NULL */
const char *pp_invalid_parameter(const double *params)
{
  const Material m = material_from(params);
  const Parameter *bad = first_invalid(m);
  if (bad) return bad->keyword;
  return invalid_combination(m);
}

/* the parameter table as JSON: a list in params[] order, each entry with its keyword
 * and default, and a switch's choices or a number's range (high null: no bound) */
const char *pp_parameter_table(void)
{
  static const std::string table = [] {
    const Material defaults;
    std::string out = "[";
    for (int k = 0; k < kParameterCount; k++)
      out += (k ? ", " : "") + parameter_json(kParameters[k], defaults);
    return out + "]";
  }();
  return table.c_str();
}
}
