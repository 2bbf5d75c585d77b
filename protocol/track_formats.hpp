#pragma once
// Serialising an estimated track: the CSV of `pdr run`, GeoJSON (offline export and the
// daemon's track endpoint), and one position as an OwnTracks location (pdrd's MQTT messages).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/local_frame.hpp"
#include "core/pipeline.hpp"

namespace pdr::protocol {

inline constexpr const char* kTrackCsvHeader = "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose";
/// The columns a track placed on the globe adds after kTrackCsvHeader's (WGS-84 degrees, the
/// floor number, and UTC seconds where the position has them, else empty).
inline constexpr const char* kPlacedTrackCsvColumns = "lat_deg,lon_deg,floor,t_unix_s";

/// Where a position is on the globe: its own `geo` (set where its site placed it), else its
/// east/north around `origin`; nullopt with neither.
std::optional<GeoPoint> placed(const PositionEvent& e, const std::optional<GeoPoint>& origin);

/// One row per step or stride under kTrackCsvHeader; t_s = event time + clock_offset_s
/// (to put it on the recording's common clock). With an `origin` (where x_m, y_m = 0, 0 is) or
/// positions placed by their site, each row also has kPlacedTrackCsvColumns (empty degrees
/// for a row placed nowhere).
std::string track_csv(const std::vector<PositionEvent>& track, double clock_offset_s,
                      const std::optional<GeoPoint>& origin = std::nullopt);

/// A FeatureCollection: one LineString of the whole track plus one Point per step or stride
/// with its properties, each position placed() with `origin` (WGS-84); one placed nowhere is
/// left out.
nlohmann::json track_geojson(const std::vector<PositionEvent>& track, const std::optional<GeoPoint>& origin,
                             double clock_offset_s);

/// GPX 1.1 (what hiking and GIS tools open): one track of one segment, a point per step or
/// stride placed() with `origin` (one placed nowhere left out), with its UTC <time> where the
/// position has one.
std::string track_gpx(const std::vector<PositionEvent>& track, const std::optional<GeoPoint>& origin,
                      std::string_view name);

/// One position of `user` as OwnTracks' location message (what its apps publish and what Home
/// Assistant's and OwnTracks Recorder's readers take): `_type` "location", `tid`, `tst` (Unix
/// seconds, `unix_s`), and placed() with `origin` `lat`, `lon` (WGS-84), `acc` (metres, the
/// position's 1-sigma) and `cog` (degrees); without one these are left out, as a position
/// relative to the walk's start has no place on the globe. pdrd's own fields come beside them:
/// `user`, `t_s`, `east_m`, `north_m`, `heading_deg`, `height_m`, `floor`, `state`, `pose`.
nlohmann::json owntracks_location(std::string_view user, const PositionEvent& position,
                                  const std::optional<GeoPoint>& origin, std::int64_t unix_s);

}  // namespace pdr::protocol
