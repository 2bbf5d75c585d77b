#pragma once
// Geographic coordinates <-> local east/north metres around an origin (a local tangent plane on
// the WGS-84 ellipsoid). Accurate to centimetres over the few hundred metres of a building.

#include <Eigen/Core>

namespace pdr {

struct GeoPoint {
  double lat_deg = 0;
  double lon_deg = 0;
};

/// East/north metres of `p` relative to `origin`.
Eigen::Vector2d to_local(const GeoPoint& origin, const GeoPoint& p);

/// The geographic point at east/north metres `en` from `origin`.
GeoPoint to_geographic(const GeoPoint& origin, const Eigen::Vector2d& en);

}  // namespace pdr
