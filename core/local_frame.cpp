#include "core/local_frame.hpp"

#include <cmath>

namespace pdr {

namespace {

constexpr double kEquatorialRadius_m = 6378137.0;
constexpr double kEccentricitySquared = 6.69437999014e-3;
constexpr double kDegToRad = M_PI / 180.0;

// Radii of curvature at a latitude: meridian (north-south) and prime vertical (east-west).
struct Radii {
  double meridian_m;
  double prime_vertical_m;
};

Radii radii_at(double lat_deg) {
  const double s = std::sin(lat_deg * kDegToRad);
  const double w = std::sqrt(1.0 - kEccentricitySquared * s * s);
  return {kEquatorialRadius_m * (1.0 - kEccentricitySquared) / (w * w * w), kEquatorialRadius_m / w};
}

}  // namespace

Eigen::Vector2d to_local(const GeoPoint& origin, const GeoPoint& p) {
  const Radii r = radii_at(origin.lat_deg);
  const double east = (p.lon_deg - origin.lon_deg) * kDegToRad * r.prime_vertical_m * std::cos(origin.lat_deg * kDegToRad);
  const double north = (p.lat_deg - origin.lat_deg) * kDegToRad * r.meridian_m;
  return {east, north};
}

GeoPoint to_geographic(const GeoPoint& origin, const Eigen::Vector2d& en) {
  const Radii r = radii_at(origin.lat_deg);
  return {origin.lat_deg + en.y() / (r.meridian_m * kDegToRad),
          origin.lon_deg + en.x() / (r.prime_vertical_m * std::cos(origin.lat_deg * kDegToRad) * kDegToRad)};
}

}  // namespace pdr
