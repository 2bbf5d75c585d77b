#include "protocol/magnetometer_calibration_json.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace pdr {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument("magnetometer calibration: " + field + " " + why);
}

double number(const nlohmann::json& j, const std::string& field) {
  if (!j.is_number()) fail(field, "must be a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) fail(field, "must be finite");
  return x;
}

Eigen::Vector3d vector3(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) fail(field, "must be an array of 3 numbers");
  return {number(j[0], field), number(j[1], field), number(j[2], field)};
}

// Physical bounds on an uploaded calibration. A phone's hard iron is hundreds of microtesla
// at most; its soft iron scales and shears the field by tens of percent, so an entry of 5 or a
// matrix that squashes space (determinant near 0) is an error, as is a field no fit gives.
constexpr double kMaxAbsOffset_ut = 1e4;
constexpr double kMaxAbsSoftIron = 5;
constexpr double kMinSoftIronDeterminant = 0.01;
constexpr double kMaxField_ut = 1000;
constexpr const char* kFields[] = {"model",    "offset_ut", "soft_iron",       "field_ut",    "residual",
                                   "coverage", "samples",   "ellipsoid_issue", "sphere_issue"};

double number_within(const nlohmann::json& j, const std::string& field, double lo, double hi) {
  const double x = number(j, field);
  if (!(x >= lo && x <= hi))
    fail(field, "must be within " + std::to_string(std::lround(lo)) + " and " + std::to_string(std::lround(hi)));
  return x;
}

template <class Enum, std::size_t N>
Enum parse_enum(const nlohmann::json& j, const std::string& field, const Enum (&values)[N]) {
  if (!j.is_string()) fail(field, "must be a string");
  for (Enum e : values) {
    if (j.get<std::string>() == to_string(e)) return e;
  }
  fail(field, "has an unknown value '" + j.get<std::string>() + "'");
}

constexpr MagModel kModels[] = {MagModel::None, MagModel::Sphere, MagModel::Ellipsoid};
constexpr MagFitIssue kIssues[] = {MagFitIssue::None,
                                   MagFitIssue::TooFewSamples,
                                   MagFitIssue::PoorCoverage,
                                   MagFitIssue::Degenerate,
                                   MagFitIssue::FieldOutOfRange,
                                   MagFitIssue::ShapeTooStrong,
                                   MagFitIssue::ResidualTooLarge};

}  // namespace

void to_json(nlohmann::json& j, const MagCalibration& c) {
  const Eigen::Matrix3d& w = c.soft_iron;
  j = nlohmann::json{
      {"model", to_string(c.model)},
      {"offset_ut", {c.offset_ut.x(), c.offset_ut.y(), c.offset_ut.z()}},
      {"soft_iron", {{w(0, 0), w(0, 1), w(0, 2)}, {w(1, 0), w(1, 1), w(1, 2)}, {w(2, 0), w(2, 1), w(2, 2)}}},
      {"field_ut", c.field_ut},
      {"residual", c.residual},
      {"coverage", c.coverage},
      {"samples", c.samples},
      {"ellipsoid_issue", to_string(c.ellipsoid_issue)},
      {"sphere_issue", to_string(c.sphere_issue)},
  };
}

nlohmann::json fitted_calibration_json(const MagCalibration& c, std::span<const Eigen::Vector3d> raw_ut,
                                       const std::string& name, const std::string& format,
                                       std::optional<double> android_cv) {
  std::vector<Eigen::Vector3d> calibrated;
  calibrated.reserve(raw_ut.size());
  for (const auto& m : raw_ut) calibrated.push_back(apply(c, m));
  nlohmann::json cv = {{"raw", magnitude_cv(raw_ut)}, {"calibrated", magnitude_cv(calibrated)}, {"android", nullptr}};
  if (android_cv) cv["android"] = *android_cv;
  return {{"magnetometer", c},
          {"fitted_from", {{"name", name}, {"format", format}, {"readings", raw_ut.size()}, {"magnitude_cv", cv}}}};
}

void from_json(const nlohmann::json& j, MagCalibration& out) {
  if (!j.is_object()) fail("calibration", "must be a JSON object");
  for (const auto& [key, unused] : j.items()) {
    if (std::find(std::begin(kFields), std::end(kFields), key) == std::end(kFields)) fail(key, "is an unknown field");
  }
  for (const char* field : {"model", "offset_ut", "soft_iron"}) {
    if (!j.contains(field)) fail(field, "is missing");
  }
  MagCalibration c;
  c.model = parse_enum(j.at("model"), "model", kModels);
  c.offset_ut = vector3(j.at("offset_ut"), "offset_ut");
  if (c.offset_ut.cwiseAbs().maxCoeff() > kMaxAbsOffset_ut) fail("offset_ut", "is beyond 10000 microtesla");
  const nlohmann::json& rows = j.at("soft_iron");
  if (!rows.is_array() || rows.size() != 3) fail("soft_iron", "must be 3 rows of 3 numbers");
  for (int r = 0; r < 3; ++r) c.soft_iron.row(r) = vector3(rows[static_cast<std::size_t>(r)], "soft_iron").transpose();
  if (c.soft_iron.cwiseAbs().maxCoeff() > kMaxAbsSoftIron) fail("soft_iron", "has an entry beyond +-5");
  if (!(c.soft_iron.determinant() >= kMinSoftIronDeterminant)) {
    fail("soft_iron", "must have a determinant of at least 0.01");
  }
  if (j.contains("field_ut")) c.field_ut = number_within(j.at("field_ut"), "field_ut", 0, kMaxField_ut);
  if (j.contains("residual")) c.residual = number_within(j.at("residual"), "residual", 0, kMaxAbsOffset_ut);
  if (j.contains("coverage")) c.coverage = number_within(j.at("coverage"), "coverage", 0, 1);
  if (j.contains("samples")) {
    if (!j.at("samples").is_number_unsigned()) fail("samples", "must be a count");
    c.samples = j.at("samples").get<std::size_t>();
  }
  if (j.contains("ellipsoid_issue"))
    c.ellipsoid_issue = parse_enum(j.at("ellipsoid_issue"), "ellipsoid_issue", kIssues);
  if (j.contains("sphere_issue")) c.sphere_issue = parse_enum(j.at("sphere_issue"), "sphere_issue", kIssues);
  out = c;
}

}  // namespace pdr
