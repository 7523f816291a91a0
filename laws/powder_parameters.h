/* powder_parameters.h -- the law's parameters as one table (engine-free).
 *
 * Each entry names a parameter by its keyword (pair_style powder, the C ABI), says where
 * its value lives in Material (powder_law.h, whose member initialisers are the defaults)
 * and what it may be: a Range for a number, the Choices of a switch in the order of its
 * enum.  The order of the table is the order of the C ABI's parameter vector.
 * PairPowder::settings parses its keywords from here, the C ABI fills a Material from
 * here, and tests/laws/test_powder_parameters.py holds this table equal to
 * analysis/model/parameters.py.
 */
#ifndef POWDERPACK_POWDER_PARAMETERS_H
#define POWDERPACK_POWDER_PARAMETERS_H

#include "powder_law.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace powderpack {

/* A number as short as it reads back exactly (0, 0.5, 1.65e-10). */
inline std::string number_text(double x) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, x).ptr;
  return std::string(buf, end);
}

/* Allowed values of a number: finite, > low (>= low if low_inclusive), < high, and
 * > the value of the parameter `above` when there is one (D_max > D_min). */
struct Range {
  double low = 0.0;
  bool low_inclusive = false;
  double high = std::numeric_limits<double>::infinity();
  double Material::*above = nullptr;
  const char *above_keyword = nullptr;

  bool contains(const Material &m, double x) const {
    const bool beyond_low = low_inclusive ? x >= low : x > low;
    return std::isfinite(x) && beyond_low && x < high && (above == nullptr || x > m.*above);
  }
  /* "must be > 0", "must lie in (0, 0.5)", "must exceed dmin = 1.65e-10" */
  std::string text(const Material &m) const {
    if (above) return std::string("must exceed ") + above_keyword + " = " + number_text(m.*above);
    if (std::isfinite(high))
      return std::string("must lie in ") + (low_inclusive ? "[" : "(") + number_text(low) + ", " +
             number_text(high) + ")";
    return std::string("must be ") + (low_inclusive ? ">= " : "> ") + number_text(low);
  }
};

/* The names a switch takes; a name's index is its enum value. */
struct Choices {
  const char *const *names = nullptr;
  int count = 0;

  int index_of(const char *name) const {
    for (int k = 0; k < count; k++)
      if (std::strcmp(names[k], name) == 0) return k;
    return -1;
  }
  std::string list() const {    // "none, jkr, jkr+vdw"
    std::string out;
    for (int k = 0; k < count; k++) out += (k ? ", " : "") + std::string(names[k]);
    return out;
  }
};

/* One row of the table: a number (member, range) or a switch (choices, accessors). */
struct Parameter {
  const char *keyword;
  double Material::*number = nullptr;
  Range range;
  Choices choices;
  int (*get_choice)(const Material &) = nullptr;
  void (*set_choice)(Material &, int) = nullptr;

  bool is_switch() const { return number == nullptr; }
  /* the value as the C ABI's vector holds it: a number, or a switch's choice index */
  double value(const Material &m) const {
    return is_switch() ? static_cast<double>(get_choice(m)) : m.*number;
  }
  void set(Material &m, double x) const {
    if (is_switch()) set_choice(m, static_cast<int>(x));
    else m.*number = x;
  }
};

template <class Enum, Enum Material::*member>
int get_enum(const Material &m) { return static_cast<int>(m.*member); }

template <class Enum, Enum Material::*member>
void set_enum(Material &m, int k) { m.*member = static_cast<Enum>(k); }

inline Parameter number(const char *keyword, double Material::*member, Range range) {
  Parameter p{keyword};
  p.number = member;
  p.range = range;
  return p;
}

template <class Enum, Enum Material::*member, int N>
Parameter choice(const char *keyword, const char *const (&names)[N]) {
  Parameter p{keyword};
  p.choices = Choices{names, N};
  p.get_choice = &get_enum<Enum, member>;
  p.set_choice = &set_enum<Enum, member>;
  return p;
}

inline Range above_zero() { return Range{}; }
inline Range at_least_zero() { Range r; r.low_inclusive = true; return r; }
inline Range below(double high) { Range r; r.high = high; return r; }
inline Range exceeding(double Material::*other, const char *other_keyword) {
  Range r;
  r.above = other;
  r.above_keyword = other_keyword;
  return r;
}

inline constexpr const char *kModelNames[] = {"none", "jkr", "jkr+vdw"};
inline constexpr const char *kAdhesionNames[] = {"from-model", "jkr-paper", "jkr", "dmt", "none"};
inline constexpr const char *kNonContactNames[] = {"from-model", "hamaker", "none"};
inline constexpr const char *kJkrHysteresisNames[] = {"on", "off"};
inline constexpr const char *kTensionDampingNames[] = {"allow", "clip"};
inline constexpr const char *kFrictionNormalNames[] = {"ve", "total", "pulloff"};
inline constexpr const char *kTangentialFormNames[] = {"displacement", "incremental"};
inline constexpr const char *kVdwContactNames[] = {"on", "off"};
inline constexpr const char *kRollingNames[] = {"none", "sds"};

inline const Parameter kParameters[] = {
    number("youngs", &Material::youngs_pa, above_zero()),
    number("poisson", &Material::poisson, below(0.5)),
    number("friction", &Material::friction, at_least_zero()),
    number("surface_energy", &Material::surface_energy_j_m2, at_least_zero()),
    number("hamaker", &Material::hamaker_j, at_least_zero()),
    number("dmin", &Material::d_min_m, above_zero()),
    number("dmax", &Material::d_max_m, exceeding(&Material::d_min_m, "dmin")),
    number("damping_time", &Material::damping_time_s, at_least_zero()),
    choice<Model, &Material::model>("model", kModelNames),
    choice<Adhesion, &Material::adhesion>("adhesion", kAdhesionNames),
    choice<NonContact, &Material::noncontact>("noncontact", kNonContactNames),
    choice<JkrHysteresis, &Material::jkr_hysteresis>("jkr_hysteresis", kJkrHysteresisNames),
    choice<TensionDamping, &Material::tension_damping>("tension_damping", kTensionDampingNames),
    choice<FrictionNormal, &Material::friction_normal>("friction_normal", kFrictionNormalNames),
    choice<TangentialForm, &Material::tangential_form>("tangential_form", kTangentialFormNames),
    choice<VdwContact, &Material::vdw_contact>("vdw_contact", kVdwContactNames),
    choice<Rolling, &Material::rolling>("rolling", kRollingNames),
    number("rolling_friction", &Material::rolling_friction, at_least_zero()),
    number("rolling_stiffness", &Material::rolling_stiffness, above_zero()),
    number("rolling_damping", &Material::rolling_damping, at_least_zero()),
};
inline constexpr int kParameterCount = sizeof kParameters / sizeof kParameters[0];

/* The table entry of a keyword, or nullptr. */
inline const Parameter *find_parameter(const char *keyword) {
  for (const Parameter &p : kParameters)
    if (std::strcmp(p.keyword, keyword) == 0) return &p;
  return nullptr;
}

/* The first number of m outside its range, or nullptr if m is valid. */
inline const Parameter *first_invalid(const Material &m) {
  for (const Parameter &p : kParameters)
    if (!p.is_switch() && !p.range.contains(m, m.*p.number)) return &p;
  return nullptr;
}

/* Why the switches of m make no sense together, or nullptr: vdw_contact says where the
 * Hamaker force acts, so it needs one; jkr_hysteresis is classic JKR's; rolling needs
 * friction. */
inline const char *invalid_combination(const Material &m) {
  if (m.vdw_contact == VdwContact::Off && resolved_noncontact(m) != NonContact::Hamaker)
    return "vdw_contact off needs the Hamaker force (noncontact hamaker, or model jkr+vdw)";
  if (m.jkr_hysteresis == JkrHysteresis::Off && resolved_adhesion(m) != Adhesion::Jkr)
    return "jkr_hysteresis off is a setting of classic JKR (adhesion jkr)";
  if (m.rolling == Rolling::Sds && m.friction == 0.0)
    return "rolling sds needs friction > 0 (a contact that cannot grip cannot resist rolling)";
  return nullptr;
}

/* "youngs, poisson, ..., vdw_contact" */
inline std::string keyword_list() {
  std::string out;
  for (const Parameter &p : kParameters) out += (out.empty() ? "" : ", ") + std::string(p.keyword);
  return out;
}

}    // namespace powderpack

#endif
