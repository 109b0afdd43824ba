#include "apps/report_json.h"

#include "worlds/atomic_file.h"

namespace semloc::cli {

nlohmann::ordered_json TrialReportJson(const TrialResult& r) {
  const ConvergenceSummary& s = r.summary;
  nlohmann::ordered_json j;
  j["method"] = r.method;
  j["particles"] = r.particles;
  j["seed"] = r.seed;
  j["converged"] = s.converged;
  j["success"] = s.success;
  j["converged_iteration"] =
      s.converged_iteration ? nlohmann::json(*s.converged_iteration) : nlohmann::json(nullptr);
  j["iterations"] = s.iterations;
  j["time_to_convergence_s"] =
      s.time_to_convergence_s ? nlohmann::json(*s.time_to_convergence_s) : nlohmann::json(nullptr);
  j["sim_time_s"] = s.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["final_error_m"] = s.final_error_m;
  j["final_error_yaw"] = s.final_error_yaw;
  j["start"] = {r.start.x, r.start.y, r.start.yaw_rad};
  j["max_weight"] = s.max_weight;
  j["particle_count"] = s.particle_count;
  j["error_m"] = s.error_m;
  j["error_yaw"] = s.error_yaw;
  // What Max_weight is made of (localization/filter_trace.h), one entry per update as well.
  j["filter_max_weight"] = r.trace.filter_max_weight;
  j["clusters"] = r.trace.clusters;
  j["injection_probability"] = r.trace.injection_probability;
  j["open_twins"] = r.trace.open_twins;
  j["log_w_avg"] = r.trace.log_w_avg;  // NaN (nothing weighed) is written as null
  j["log_w_avg_laser"] = r.trace.log_w_avg_laser;
  j["detections"] = r.trace.detections;
  return j;
}

void WriteJsonFile(const nlohmann::ordered_json& j, const std::string& path) {
  WriteFileAtomically(path, j.dump(2) + "\n");
}

}  // namespace semloc::cli
