#include "protocol/recording_formats.hpp"

#include "protocol/text_lines.hpp"

namespace pdr::protocol {

namespace {

// Detection looks at most this many lines of a file (IPIN headers are ~40 '%' lines).
constexpr std::size_t kDetectionLines = 500;

std::string detect_file_format(const SourceFile& file) {
  LineReader reader(file.content);
  bool any_text = false;
  while (auto line = reader.next()) {
    if (line->number > kDetectionLines) break;
    const std::string_view text = trim(line->text);
    if (text.empty()) continue;
    any_text = true;
    if (text.starts_with("%")) continue;  // IPIN header lines
    if (text.starts_with(kPdrRecording)) return kPdrRecording;
    if (is_ipin_reading_line(text)) return kIpinLogfile;
    throw FormatError(file.name, line->number,
                      "unknown format: expected a 'pdr-recording' header or IPIN 'TYPE;...' lines");
  }
  throw FormatError(file.name, 0, any_text ? "unknown format: no data line" : "empty file");
}

}  // namespace

const SourceFile* Source::find(std::string_view file_name) const {
  for (const auto& f : files) {
    if (f.name == file_name) return &f;
  }
  return nullptr;
}

std::string detect_format(const Source& source) {
  if (source.is_folder) {
    if (source.find("accelerometer.txt")) return kTyrexAttitude;
    if (source.find("accelerometer.csv")) return kOxfordSteps;
    throw FormatError(source.name, 0,
                      "unknown folder format: expected accelerometer.txt (tyrex-attitude) or "
                      "accelerometer.csv (oxford-steps)");
  }
  if (source.files.size() != 1) {
    throw FormatError(source.name, 0, "a single-file recording needs exactly one file");
  }
  return detect_file_format(source.files.front());
}

Recording parse_recording(const Source& source) {
  const std::string format = detect_format(source);
  Recording r;
  if (format == kTyrexAttitude) r = parse_tyrex_attitude(source);
  if (format == kOxfordSteps) r = parse_oxford_steps(source);
  if (format == kIpinLogfile) r = parse_ipin_logfile(source.files.front());
  if (format == kPdrRecording) r = parse_pdr_recording(source.files.front());
  r.name = source.name;
  r.format = format;
  if (r.accelerometer.empty()) throw FormatError(source.name, 0, "no accelerometer samples");
  return r;
}

}  // namespace pdr::protocol
