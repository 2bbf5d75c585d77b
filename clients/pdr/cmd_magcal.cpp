// pdr magcal PATH: fits the magnetometer calibration to a recording's raw readings and says
// how constant the field magnitude is before, after, and with Android's own hard-iron
// estimate (m - b) where the recording carries it.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "core/magnetometer_calibration.hpp"
#include "protocol/magnetometer_calibration_json.hpp"

namespace pdr::cli {

namespace {

// Android's calibrated field m - b, when the recording has a bias for every reading.
std::optional<std::vector<Eigen::Vector3d>> android_calibrated(const Recording& r) {
  if (r.magnetometer_bias.empty() || r.magnetometer_bias.size() != r.magnetometer.size()) return std::nullopt;
  std::vector<Eigen::Vector3d> out;
  out.reserve(r.magnetometer.size());
  for (std::size_t i = 0; i < r.magnetometer.size(); ++i) {
    if (r.magnetometer_bias[i].t_s != r.magnetometer[i].t_s) return std::nullopt;
    out.push_back(r.magnetometer[i].value - r.magnetometer_bias[i].value);
  }
  return out;
}

void print_table(const Recording& r, const MagCalibration& c, double cv_raw, std::optional<double> cv_android,
                 double cv_calibrated) {
  std::printf("recording      %s (%s)\n", r.name.c_str(), r.format.c_str());
  std::printf("readings       %zu magnetometer, %zu fitted\n", r.magnetometer.size(), c.samples);
  std::printf("model          %s", std::string(to_string(c.model)).c_str());
  if (c.model != MagModel::Ellipsoid) {
    std::printf(" (ellipsoid rejected: %s", std::string(to_string(c.ellipsoid_issue)).c_str());
    if (c.model == MagModel::None) std::printf("; sphere rejected: %s", std::string(to_string(c.sphere_issue)).c_str());
    std::printf(")");
  }
  std::printf("\n");
  if (c.model == MagModel::None) std::printf("               (rejected sphere below: not applied)\n");
  {
    std::printf("offset_ut      %9.3f %9.3f %9.3f\n", c.offset_ut.x(), c.offset_ut.y(), c.offset_ut.z());
    for (int row = 0; row < 3; ++row) {
      std::printf("%s %9.5f %9.5f %9.5f\n", row == 0 ? "soft_iron     " : "              ", c.soft_iron(row, 0),
                  c.soft_iron(row, 1), c.soft_iron(row, 2));
    }
    std::printf("field_ut       %.2f\n", c.field_ut);
    std::printf("residual       %.2f %%\n", 100 * c.residual);
  }
  std::printf("coverage       %.0f %% of direction cells\n", 100 * c.coverage);
  std::printf("\nfield magnitude CV (std / mean)\n");
  std::printf("  raw            %7.2f %%\n", 100 * cv_raw);
  if (cv_android) std::printf("  android m-b    %7.2f %%\n", 100 * *cv_android);
  std::printf("  calibrated     %7.2f %%\n", 100 * cv_calibrated);
}

}  // namespace

int cmd_magcal(const Words& words) {
  Args args(words, {{"json", "", "print JSON instead of text"}});
  args.expect_positionals(1, 1, "pdr magcal PATH [--json]");
  const Recording r = io::load_recording(args.positionals()[0]);
  if (r.magnetometer.empty()) throw std::runtime_error(r.name + " has no magnetometer readings");

  std::vector<Eigen::Vector3d> raw;
  raw.reserve(r.magnetometer.size());
  for (const auto& s : r.magnetometer) raw.push_back(s.value);
  const MagCalibration c = fit_mag_calibration(raw);
  const auto android = android_calibrated(r);
  const std::optional<double> cv_android = android ? std::optional<double>(magnitude_cv(*android)) : std::nullopt;
  // A user calibration as PUT /v1/users/{id}/calibration and pdr run --calibration take it.
  const nlohmann::json fitted = fitted_calibration_json(c, raw, r.name, r.format, cv_android);

  if (args.flag("json")) {
    std::cout << fitted.dump(2) << "\n";
  } else {
    const auto& cv = fitted.at("fitted_from").at("magnitude_cv");
    print_table(r, c, cv.at("raw").get<double>(), cv_android, cv.at("calibrated").get<double>());
  }
  return 0;
}

}  // namespace pdr::cli
