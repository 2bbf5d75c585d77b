#include "core/pipeline.hpp"

#include <cmath>
#include <stdexcept>

namespace pdr {

// First cut: validates and counts input; the conditioning, mode, step, stride and heading stages
// are composed here as they land.
Pipeline::Pipeline() = default;

void Pipeline::push(const RawSample& sample) {
  ++diagnostics_.samples_in;
  if (!std::isfinite(sample.t_s) || !sample.value.allFinite()) {
    ++diagnostics_.samples_dropped;
    return;
  }
}

void Pipeline::poll(std::vector<PipelineEvent>& out) {
  out.insert(out.end(), pending_.begin(), pending_.end());
  pending_.clear();
}

void Pipeline::apply_calibration(const nlohmann::json& calibration) {
  if (!calibration.is_object()) throw std::invalid_argument("calibration: must be a JSON object");
  calibration_ = calibration;
}

void Pipeline::reset(const StartState& start) {
  start_ = start;
  pending_.clear();
}

nlohmann::json Pipeline::snapshot() const {
  return {{"version", 1},
          {"start", {{"east_m", start_.east_m}, {"north_m", start_.north_m},
                     {"heading_deg", start_.heading_deg}, {"heading_known", start_.heading_known}}},
          {"calibration", calibration_}};
}

void Pipeline::restore(const nlohmann::json& snapshot) {
  if (!snapshot.is_object() || snapshot.value("version", 0) != 1) {
    throw std::invalid_argument("snapshot: unknown version");
  }
  const auto& s = snapshot.at("start");
  start_ = {s.at("east_m").get<double>(), s.at("north_m").get<double>(),
            s.at("heading_deg").get<double>(), s.at("heading_known").get<bool>()};
  calibration_ = snapshot.at("calibration");
}

}  // namespace pdr
