#include "localization/amcl_params.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <sstream>
#include <vector>

#include "worlds/input_error.h"
#include "worlds/yaml_reader.h"

namespace semloc {

const char* LaserModelTypeName(LaserModelType type) {
  switch (type) {
    case LaserModelType::kLikelihoodField: return "likelihood_field";
    case LaserModelType::kLikelihoodFieldProb: return "likelihood_field_prob";
    case LaserModelType::kBeam: return "beam";
  }
  return "likelihood_field";
}

namespace {

constexpr double kInf = INFINITY;

// One numeric parameter: its ROS name, nav2's alias (or ""), where it lives and its range.
struct ParamSpec {
  const char* name;
  const char* alias;
  double AmclParams::*as_double;  // exactly one of the two members is set
  int AmclParams::*as_int;
  double lo, hi;
  bool lo_open, hi_open;

  double Get(const AmclParams& p) const { return as_double ? p.*as_double : p.*as_int; }
  // A message when v is out of range.
  std::optional<std::string> Check(double v) const {
    const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (ok) return std::nullopt;
    return std::string(as_int ? "must be an integer in " : "must be in ") +
           (lo_open ? "(" : "[") + Number(lo) + ", " + Number(hi) + (hi_open ? ")" : "]") +
           ", got " + Number(v);
  }
  static std::string Number(double x) {
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    if (x == std::floor(x) && std::abs(x) < 1e15) return std::to_string(static_cast<int64_t>(x));
    std::ostringstream s;
    s << x;
    return s.str();
  }
};

ParamSpec Real(const char* name, const char* alias, double AmclParams::*m, double lo,
               bool lo_open, double hi, bool hi_open) {
  return {name, alias, m, nullptr, lo, hi, lo_open, hi_open};
}
ParamSpec Integer(const char* name, const char* alias, int AmclParams::*m, double lo,
                  double hi) {
  return {name, alias, nullptr, m, lo, hi, false, false};
}

const std::vector<ParamSpec>& Specs() {
  using P = AmclParams;
  static const std::vector<ParamSpec> specs = {
      Integer("min_particles", "", &P::min_particles, 1, 10'000'000),
      Integer("max_particles", "", &P::max_particles, 1, 10'000'000),
      Real("kld_err", "pf_err", &P::kld_err, 0.0, true, 1.0, true),
      Real("kld_z", "pf_z", &P::kld_z, 0.5, true, 1.0, true),
      Integer("resample_interval", "", &P::resample_interval, 1, 1'000'000),
      Real("recovery_alpha_slow", "", &P::recovery_alpha_slow, 0.0, false, 1.0, false),
      Real("recovery_alpha_fast", "", &P::recovery_alpha_fast, 0.0, false, 1.0, false),
      Real("update_min_d", "", &P::update_min_d, 0.0, false, kInf, true),
      Real("update_min_a", "", &P::update_min_a, 0.0, false, kInf, true),
      Real("odom_alpha1", "alpha1", &P::odom_alpha1, 0.0, false, kInf, true),
      Real("odom_alpha2", "alpha2", &P::odom_alpha2, 0.0, false, kInf, true),
      Real("odom_alpha3", "alpha3", &P::odom_alpha3, 0.0, false, kInf, true),
      Real("odom_alpha4", "alpha4", &P::odom_alpha4, 0.0, false, kInf, true),
      Integer("laser_max_beams", "max_beams", &P::laser_max_beams, 2, 100'000),
      Real("laser_z_hit", "z_hit", &P::laser_z_hit, 0.0, false, 1.0, false),
      Real("laser_z_rand", "z_rand", &P::laser_z_rand, 0.0, false, 1.0, false),
      Real("laser_z_short", "z_short", &P::laser_z_short, 0.0, false, 1.0, false),
      Real("laser_z_max", "z_max", &P::laser_z_max, 0.0, false, 1.0, false),
      Real("laser_lambda_short", "lambda_short", &P::laser_lambda_short, 0.0, true, kInf, true),
      Real("laser_sigma_hit", "sigma_hit", &P::laser_sigma_hit, 0.0, true, kInf, true),
      Real("laser_likelihood_max_dist", "", &P::laser_likelihood_max_dist, 0.0, true, kInf,
           true),
      Real("laser_min_range", "", &P::laser_min_range, -kInf, true, kInf, true),
      Real("laser_max_range", "", &P::laser_max_range, -kInf, true, kInf, true),
      Integer("num_threads", "", &P::num_threads, 1, 256),
  };
  return specs;
}

constexpr const char* kLaserModelTypeKey = "laser_model_type";

// Checks across fields; `fail(field, what)` reports and throws.
void CheckRelations(const AmclParams& p,
                    const std::function<void(const std::string&, const std::string&)>& fail) {
  if (p.max_particles < p.min_particles) {
    fail("max_particles", "must be >= min_particles (" + std::to_string(p.min_particles) +
                              "), got " + std::to_string(p.max_particles));
  }
  if (p.laser_model_type != LaserModelType::kBeam && !(p.laser_z_hit + p.laser_z_rand > 0.0)) {
    fail("laser_z_hit", "laser_z_hit + laser_z_rand must be > 0");
  }
  if (p.laser_model_type == LaserModelType::kBeam &&
      !(p.laser_z_hit + p.laser_z_rand + p.laser_z_short + p.laser_z_max > 0.0)) {
    fail("laser_z_hit", "the beam model's mixture weights must not all be 0");
  }
  // Probabilistic Robotics 8.3.5: 0 <= alpha_slow << alpha_fast. A fast average slower than
  // the slow one would inject particles exactly when the fit improves.
  if (p.recovery_alpha_slow > 0.0 && !(p.recovery_alpha_fast > p.recovery_alpha_slow)) {
    fail("recovery_alpha_fast",
         "must exceed recovery_alpha_slow when recovery is on (0 <= alpha_slow << alpha_fast)");
  }
  if (p.laser_min_range >= 0.0 && p.laser_max_range >= 0.0 &&
      !(p.laser_max_range > p.laser_min_range)) {
    fail("laser_max_range", "must exceed laser_min_range");
  }
}

AmclParams ParseRoot(const YamlField& root) {
  if (!root.IsMap()) root.Fail("expected a mapping of AMCL parameter names to values");
  // `semantic:` is the semantic methods' block (semantic_params.h), read by their parser.
  std::vector<std::string> allowed{kLaserModelTypeKey, "semantic"};
  for (const ParamSpec& s : Specs()) {
    allowed.push_back(s.name);
    if (*s.alias) allowed.push_back(s.alias);
  }
  root.CheckKeys(allowed);

  AmclParams p;
  // The field a parameter was given under (name or alias), if any.
  const auto given = [&](const ParamSpec& s) -> std::optional<YamlField> {
    const bool has_name = root.Has(s.name);
    const bool has_alias = *s.alias && root.Has(s.alias);
    if (has_name && has_alias) {
      root[s.alias].Fail(std::string("given twice, as '") + s.name + "' and as its alias '" +
                         s.alias + "'");
    }
    if (has_name) return root[s.name];
    if (has_alias) return root[s.alias];
    return std::nullopt;
  };
  for (const ParamSpec& s : Specs()) {
    const std::optional<YamlField> f = given(s);
    if (!f) continue;
    const double v = s.as_int ? static_cast<double>(f->AsInt()) : f->AsDouble();
    if (auto err = s.Check(v)) f->Fail(*err);
    if (s.as_int) {
      p.*s.as_int = static_cast<int>(v);
    } else {
      p.*s.as_double = v;
    }
  }
  if (root.Has(kLaserModelTypeKey)) {
    const YamlField f = root[kLaserModelTypeKey];
    const std::string s = f.AsString();
    if (s == "likelihood_field") {
      p.laser_model_type = LaserModelType::kLikelihoodField;
    } else if (s == "likelihood_field_prob") {
      p.laser_model_type = LaserModelType::kLikelihoodFieldProb;
    } else if (s == "beam") {
      p.laser_model_type = LaserModelType::kBeam;
    } else {
      f.Fail("unknown laser model '" + s +
             "' (expected likelihood_field, likelihood_field_prob or beam)");
    }
  }
  CheckRelations(p, [&](const std::string& field, const std::string& what) {
    // Point at the line that set the field when the file sets it.
    for (const ParamSpec& s : Specs()) {
      if (field != s.name) continue;
      if (const std::optional<YamlField> f = given(s)) f->Fail(what);
    }
    throw InputError(root.file(), 0, field, what);
  });
  return p;
}

}  // namespace

AmclParams ParseAmclParams(const std::string& yaml_text, const std::string& name) {
  return ParseRoot(YamlField::LoadString(yaml_text, name));
}

AmclParams LoadAmclParams(const std::string& yaml_path) {
  return ParseRoot(YamlField::LoadFile(yaml_path));
}

void CheckAmclParams(const AmclParams& p, const std::string& source) {
  for (const ParamSpec& s : Specs()) {
    if (auto err = s.Check(s.Get(p))) throw InputError(source, 0, s.name, *err);
  }
  CheckRelations(p, [&](const std::string& field, const std::string& what) {
    throw InputError(source, 0, field, what);
  });
}

}  // namespace semloc
