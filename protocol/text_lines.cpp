#include "protocol/text_lines.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "protocol/recording_formats.hpp"

namespace pdr::protocol {

namespace {

// Examples quoted in messages are cut to this many characters (hostile lines can be huge).
constexpr std::size_t kMaxDetailChars = 60;

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string quoted_example(std::string_view text) {
  std::string out = "'";
  out += text.substr(0, kMaxDetailChars);
  if (text.size() > kMaxDetailChars) out += "...";
  return out + "'";
}

}  // namespace

std::optional<TextLine> LineReader::next() {
  if (rest_.empty()) return std::nullopt;
  TextLine line;
  line.number = ++number_;
  const auto end = rest_.find('\n');
  line.terminated = end != std::string_view::npos;
  line.text = rest_.substr(0, end);
  rest_ = line.terminated ? rest_.substr(end + 1) : std::string_view{};
  if (!line.text.empty() && line.text.back() == '\r') line.text.remove_suffix(1);
  return line;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

void split_fields(std::string_view line, char separator, std::vector<std::string_view>& out) {
  out.clear();
  while (true) {
    const auto end = line.find(separator);
    out.push_back(trim(line.substr(0, end)));
    if (end == std::string_view::npos) return;
    line.remove_prefix(end + 1);
  }
}

void split_whitespace(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

std::optional<double> parse_double(std::string_view field) {
  double value = 0;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (field.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<std::int64_t> parse_int64(std::string_view field) {
  std::int64_t value = 0;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (field.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

SkipCounter::SkipCounter(std::string file, std::string stream) : file_(std::move(file)), stream_(std::move(stream)) {}

void SkipCounter::skip(const TextLine& line, const char* reason, std::string_view detail) {
  ++lines_;
  if (skipped_++ == 0) first_skipped_line_ = line.number;
  Occurrence& o = by_reason_[reason];
  if (o.count++ == 0) {
    o.first_line = line.number;
    if (!detail.empty()) o.first_detail = quoted_example(detail);
  }
}

void SkipCounter::skip_malformed(const TextLine& line, const char* reason, std::string_view detail) {
  skip(line, line.terminated ? reason : skip_reason::kTruncated, detail);
}

void SkipCounter::report(std::vector<std::string>& problems) const {
  if (skipped_ == 0) return;
  std::string summary = std::to_string(skipped_) + " of " + std::to_string(lines_) + " lines skipped";
  if (!stream_.empty()) summary = stream_ + ": " + summary;
  summary += " (";
  bool first = true;
  for (const auto& [reason, o] : by_reason_) {
    if (!first) summary += "; ";
    first = false;
    summary += std::to_string(o.count) + " " + std::string(reason) + ", first at line " + std::to_string(o.first_line);
    if (!o.first_detail.empty()) summary += ": " + o.first_detail;
  }
  summary += ")";
  const double tolerated = std::max(1.0, kMaxSkippedFraction * static_cast<double>(lines_));
  if (static_cast<double>(skipped_) > tolerated) {
    throw FormatError(file_, first_skipped_line_, "too many bad lines: " + summary);
  }
  problems.push_back(file_ + ": " + summary);
}

}  // namespace pdr::protocol
