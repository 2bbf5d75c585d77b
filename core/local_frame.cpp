#include "core/local_frame.hpp"

#include <cmath>

#include "core/angle.hpp"

namespace pdr {

namespace {

constexpr double kEquatorialRadius_m = 6378137.0;
constexpr double kEccentricitySquared = 6.69437999014e-3;

// Radii of curvature at a latitude: meridian (north-south) and prime vertical (east-west).
struct Radii {
  double meridian_m;
  double prime_vertical_m;
};

Radii radii_at(double lat_deg) {
  const double s = std::sin(deg_to_rad(lat_deg));
  const double w = std::sqrt(1.0 - kEccentricitySquared * s * s);
  return {kEquatorialRadius_m * (1.0 - kEccentricitySquared) / (w * w * w), kEquatorialRadius_m / w};
}

}  // namespace

Eigen::Vector2d to_local(const GeoPoint& origin, const GeoPoint& p) {
  const Radii r = radii_at(origin.lat_deg);
  const double east =
      deg_to_rad(p.lon_deg - origin.lon_deg) * r.prime_vertical_m * std::cos(deg_to_rad(origin.lat_deg));
  const double north = deg_to_rad(p.lat_deg - origin.lat_deg) * r.meridian_m;
  return {east, north};
}

GeoPoint to_geographic(const GeoPoint& origin, const Eigen::Vector2d& en) {
  const Radii r = radii_at(origin.lat_deg);
  return {origin.lat_deg + en.y() / (r.meridian_m * deg_to_rad(1)),
          origin.lon_deg + en.x() / (r.prime_vertical_m * std::cos(deg_to_rad(origin.lat_deg)) * deg_to_rad(1))};
}

}  // namespace pdr
