#pragma once
// Serialising an estimated track: the CSV of `pdr run` and GeoJSON (offline export and the
// daemon's track endpoint).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/local_frame.hpp"
#include "core/pipeline.hpp"

namespace pdr::protocol {

inline constexpr const char* kTrackCsvHeader = "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose";

/// One row per step or stride under kTrackCsvHeader; t_s = event time + clock_offset_s
/// (to put it on the recording's common clock).
std::string track_csv(const std::vector<PositionEvent>& track, double clock_offset_s);

/// A FeatureCollection: one LineString of the whole track plus one Point per step or stride
/// with its properties. East/north metres are placed around `origin` (WGS-84).
nlohmann::json track_geojson(const std::vector<PositionEvent>& track, const GeoPoint& origin, double clock_offset_s);

}  // namespace pdr::protocol
