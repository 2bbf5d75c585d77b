#pragma once
// The REST API's sites (server/site_registry.hpp): /v1/sites and /v1/sites/{id}[/floors/{n}].

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "server/rest_api.hpp"

namespace pdr::server {

/// A site's body (its floor plans inline) may be larger than other REST bodies: a mall's five
/// floors are about a megabyte of GeoJSON.
inline constexpr std::uint64_t kMaxSiteBodyBytes = 16u << 20;
inline constexpr std::string_view kSitesPath = "/v1/sites/";

/// `parts`: the path's segments, "v1", "sites", ...; `method` GET (HEAD), PUT or DELETE, as the
/// router allowed it and with the token it checked.
HttpResponse site_request(SharedState& state, const std::string& method, const std::vector<std::string>& parts,
                          const std::string& body);

}  // namespace pdr::server
