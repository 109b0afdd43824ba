#include "localization/semantic_params.h"

#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <vector>

#include "worlds/input_error.h"
#include "worlds/yaml_reader.h"

namespace semloc {

SemanticParams PaperSemanticParams() { return SemanticParams{}; }

SemanticParams SemanticPlusParams() {
  SemanticParams p;
  p.paper_ring = false;
  p.heading_from_bearing = true;
  p.ring_agreement = true;
  p.reject_blocked = true;
  p.measurement_model = true;
  p.semantic_recovery = true;
  p.recovery_relative_fit = true;
  p.late_landmark_part = true;
  p.initial_weights = true;
  p.ambiguity_guard = true;
  p.grid_twins = true;
  p.estimate_hysteresis = true;
  p.free_space_model = true;
  return p;
}

namespace {

// One scalar field: its name, where it lives and its range [lo, hi] (open where said).
template <typename Owner>
struct Field {
  const char* name;
  double Owner::*real = nullptr;
  int Owner::*integer = nullptr;
  bool Owner::*flag = nullptr;
  double lo = 0.0, hi = 0.0;
  bool lo_open = false;

  std::optional<std::string> Check(const Owner& o) const {
    if (flag) return std::nullopt;
    const double v = real ? o.*real : o.*integer;
    if ((lo_open ? v > lo : v >= lo) && v <= hi && std::isfinite(v)) return std::nullopt;
    std::ostringstream s;
    s << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << v;
    return s.str();
  }
  void Read(const YamlField& f, Owner* o) const {
    if (flag) {
      o->*flag = f.AsBool();
    } else if (integer) {
      o->*integer = static_cast<int>(f.AsInt());
    } else {
      o->*real = f.AsDouble();
    }
    if (auto err = Check(*o)) f.Fail(*err);
  }
};

template <typename Owner>
Field<Owner> Real(const char* name, double Owner::*m, double lo, double hi, bool lo_open) {
  return {name, m, nullptr, nullptr, lo, hi, lo_open};
}
template <typename Owner>
Field<Owner> Integer(const char* name, int Owner::*m, double lo, double hi) {
  return {name, nullptr, m, nullptr, lo, hi, false};
}
template <typename Owner>
Field<Owner> Flag(const char* name, bool Owner::*m) {
  return {name, nullptr, nullptr, m, 0.0, 0.0, false};
}

const std::vector<Field<SemanticMeasurementParams>>& MeasurementFields() {
  using M = SemanticMeasurementParams;
  static const std::vector<Field<M>> fields = {
      Real<M>("range_sigma_m", &M::range_sigma_m, 0.0, 100.0, true),
      Real<M>("bearing_sigma_rad", &M::bearing_sigma_rad, 0.0, M_PI, true),
      Real<M>("range_offset_fraction", &M::range_offset_fraction, 0.0, 1.0, false),
      Real<M>("visible_depth_fraction", &M::visible_depth_fraction, 0.0, 1.0, false),
      Real<M>("clutter_weight", &M::clutter_weight, 0.0, 1.0, true),
      Real<M>("detection_prob", &M::detection_prob, 0.0, 0.999, false),
      Real<M>("miss_range_m", &M::miss_range_m, 0.0, 100.0, false),
      Real<M>("fov_half_rad", &M::fov_half_rad, 0.0, M_PI, true),
      Real<M>("max_range_m", &M::max_range_m, 0.0, 100.0, true),
      Real<M>("min_range_m", &M::min_range_m, 0.0, 100.0, false),
      Real<M>("max_log_ratio", &M::max_log_ratio, 0.0, 100.0, true),
  };
  return fields;
}

const std::vector<Field<SemanticParams>>& Fields() {
  using P = SemanticParams;
  static const std::vector<Field<P>> fields = {
      Real<P>("epsilon", &P::epsilon, 0.0, 1.0, false),
      Real<P>("ring_sigma_m", &P::ring_sigma_m, 0.0, 10.0, true),
      Flag<P>("paper_ring", &P::paper_ring),
      Flag<P>("heading_from_bearing", &P::heading_from_bearing),
      Real<P>("heading_sigma_rad", &P::heading_sigma_rad, 0.0, M_PI, false),
      Flag<P>("ring_agreement", &P::ring_agreement),
      Integer<P>("agreement_candidates", &P::agreement_candidates, 1, 1000),
      Flag<P>("reject_blocked", &P::reject_blocked),
      Real<P>("clearance_m", &P::clearance_m, 0.0, 2.0, false),
      Integer<P>("max_rejections", &P::max_rejections, 1, 10000),
      Flag<P>("measurement_model", &P::measurement_model),
      Flag<P>("semantic_recovery", &P::semantic_recovery),
      Flag<P>("recovery_relative_fit", &P::recovery_relative_fit),
      Flag<P>("late_landmark_part", &P::late_landmark_part),
      Flag<P>("initial_weights", &P::initial_weights),
      Flag<P>("ambiguity_guard", &P::ambiguity_guard),
      Flag<P>("grid_twins", &P::grid_twins),
      Flag<P>("estimate_hysteresis", &P::estimate_hysteresis),
      Real<P>("twin_told_apart_log_ratio", &P::twin_told_apart_log_ratio, 0.0, 1000.0, true),
      Real<P>("twin_switch_log_ratio", &P::twin_switch_log_ratio, 0.0, 1000.0, true),
      Real<P>("twin_separation_m", &P::twin_separation_m, 0.0, 1000.0, true),
      Real<P>("rival_min_weight", &P::rival_min_weight, 0.0, 1.0, false),
      Integer<P>("twin_history_updates", &P::twin_history_updates, 0, 1000),
      Real<P>("twin_free_space_log_ratio", &P::twin_free_space_log_ratio, 0.0, 100.0, false),
      Real<P>("twin_free_space_margin_m", &P::twin_free_space_margin_m, 0.0, 10.0, false),
      Real<P>("twin_free_space_spread_rad", &P::twin_free_space_spread_rad, 0.0, 1.0, false),
      Real<P>("twin_free_space_consistent_fraction", &P::twin_free_space_consistent_fraction, 0.0,
              1.0, false),
      Real<P>("twin_free_space_violating_fraction", &P::twin_free_space_violating_fraction, 0.0,
              1.0, false),
      Flag<P>("free_space_model", &P::free_space_model),
      Integer<P>("free_space_beams", &P::free_space_beams, 1, 10000),
      Real<P>("free_space_log_penalty", &P::free_space_log_penalty, 0.0, 100.0, false),
      Real<P>("free_space_lateral_m", &P::free_space_lateral_m, 0.0, 1.0, false),
  };
  return fields;
}

template <typename Owner>
std::vector<std::string> Names(const std::vector<Field<Owner>>& fields) {
  std::vector<std::string> names;
  for (const auto& f : fields) names.push_back(f.name);
  return names;
}

}  // namespace

SemanticParams ParseSemanticParams(const YamlField& block, SemanticParams p) {
  if (!block.IsMap()) block.Fail("expected a mapping of semantic parameter names to values");
  std::vector<std::string> allowed = Names(Fields());
  allowed.push_back("measurement");
  block.CheckKeys(allowed);
  for (const auto& f : Fields()) {
    if (block.Has(f.name)) f.Read(block[f.name], &p);
  }
  if (block.Has("measurement")) {
    const YamlField m = block["measurement"];
    if (!m.IsMap()) m.Fail("expected a mapping of measurement parameter names to values");
    m.CheckKeys(Names(MeasurementFields()));
    for (const auto& f : MeasurementFields()) {
      if (m.Has(f.name)) f.Read(m[f.name], &p.measurement);
    }
    if (!(p.measurement.min_range_m < p.measurement.max_range_m)) {
      m.Fail("min_range_m must be below max_range_m");
    }
  }
  return p;
}

void CheckSemanticParams(const SemanticParams& p, const std::string& source) {
  for (const auto& f : Fields()) {
    if (auto err = f.Check(p)) throw InputError(source, 0, f.name, *err);
  }
  for (const auto& f : MeasurementFields()) {
    if (auto err = f.Check(p.measurement)) {
      throw InputError(source, 0, std::string("measurement.") + f.name, *err);
    }
  }
  if (!(p.measurement.min_range_m < p.measurement.max_range_m)) {
    throw InputError(source, 0, "measurement.min_range_m", "must be below max_range_m");
  }
}

}  // namespace semloc
