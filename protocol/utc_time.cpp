#include "protocol/utc_time.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace pdr::protocol {

namespace {

// Days from 1970-01-01 to a proleptic Gregorian date (Howard Hinnant's days_from_civil), so
// neither the process's time zone nor timegm's range is involved.
long long days_from_civil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int y, int m) {
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && leap(y) ? 29 : kDays[m - 1];
}

// `n` digits at text[at...]; advances `at`.
std::optional<int> digits(std::string_view text, std::size_t& at, std::size_t n) {
  if (at + n > text.size()) return std::nullopt;
  int v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[at + i];
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  at += n;
  return v;
}

bool literal(std::string_view text, std::size_t& at, char c) {
  if (at >= text.size() || text[at] != c) return false;
  ++at;
  return true;
}

std::optional<double> parse_iso(std::string_view text) {
  std::size_t at = 0;
  const auto y = digits(text, at, 4);
  if (!y || !literal(text, at, '-')) return std::nullopt;
  const auto mo = digits(text, at, 2);
  if (!mo || !literal(text, at, '-')) return std::nullopt;
  const auto d = digits(text, at, 2);
  if (!d || !(literal(text, at, 'T') || literal(text, at, 't') || literal(text, at, ' '))) return std::nullopt;
  const auto h = digits(text, at, 2);
  if (!h || !literal(text, at, ':')) return std::nullopt;
  const auto mi = digits(text, at, 2);
  if (!mi || !literal(text, at, ':')) return std::nullopt;
  const auto s = digits(text, at, 2);
  if (!s || *y < 1970 || *mo < 1 || *mo > 12 || *d < 1 || *d > days_in_month(*y, *mo) || *h > 23 || *mi > 59 ||
      *s > 59) {
    return std::nullopt;
  }
  double fraction = 0;
  if (literal(text, at, '.')) {
    double scale = 0.1;
    const std::size_t first = at;
    while (at < text.size() && text[at] >= '0' && text[at] <= '9') {
      fraction += (text[at] - '0') * scale;
      scale /= 10;
      ++at;
    }
    if (at == first) return std::nullopt;
  }
  int offset_s = 0;
  if (!(literal(text, at, 'Z') || literal(text, at, 'z'))) {
    const int sign = literal(text, at, '+') ? 1 : literal(text, at, '-') ? -1 : 0;
    if (sign == 0) return std::nullopt;
    const auto oh = digits(text, at, 2);
    if (!oh || !literal(text, at, ':')) return std::nullopt;
    const auto om = digits(text, at, 2);
    if (!om || *oh > 23 || *om > 59) return std::nullopt;
    offset_s = sign * (*oh * 3600 + *om * 60);
  }
  if (at != text.size()) return std::nullopt;
  const long long days = days_from_civil(*y, static_cast<unsigned>(*mo), static_cast<unsigned>(*d));
  return static_cast<double>(days * 86400 + *h * 3600 + *mi * 60 + *s - offset_s) + fraction;
}

}  // namespace

std::optional<std::string> iso_utc(double unix_s) {
  if (!std::isfinite(unix_s) || unix_s < 0 || unix_s > kMaxUnixS) return std::nullopt;
  // Milliseconds rounded first, so 59.9996 s is the next minute rather than "59.1000".
  const auto ms_total = static_cast<long long>(std::llround(unix_s * 1000));
  const std::time_t t = static_cast<std::time_t>(ms_total / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char out[96];  // room for any int the format could print, so nothing is truncated
  std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms_total % 1000));
  return std::string(out);
}

std::optional<double> parse_utc(std::string_view text) {
  if (text.empty()) return std::nullopt;
  std::optional<double> t;
  if (text.find(':') != std::string_view::npos) {
    t = parse_iso(text);
  } else {
    double v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec == std::errc() && end == text.data() + text.size()) t = v;
  }
  if (t && *t >= 0 && *t <= kMaxUnixS) return t;
  return std::nullopt;
}

}  // namespace pdr::protocol
