#pragma once
// UTC instants as text: ISO 8601 (what GPX, CSV readers and people write) against seconds since
// the Unix epoch (what pdrd stores). A time must say its zone ("Z", or an offset such as
// "+01:00"): one without is refused rather than guessed.

#include <optional>
#include <string>
#include <string_view>

namespace pdr::protocol {

/// The latest instant written: 9999-12-31T23:59:59Z, as ISO 8601 has four digits of year.
inline constexpr double kMaxUnixS = 253402300799.0;

/// "2026-12-25T13:20:49.125Z"; nullopt outside 1970 to kMaxUnixS, or not finite.
std::optional<std::string> iso_utc(double unix_s);

/// Seconds since the epoch from ISO 8601 "YYYY-MM-DDTHH:MM:SS[.fraction](Z|+HH:MM|-HH:MM)",
/// or from a plain number of seconds; nullopt for anything else.
std::optional<double> parse_utc(std::string_view text);

}  // namespace pdr::protocol
