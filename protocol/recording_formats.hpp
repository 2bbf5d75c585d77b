#pragma once
// Importers for every recording format pdr reads, with automatic format detection, and the
// serializer of the project's own format. Pure parsing: the caller reads the bytes
// (clients/io does) and hands them over here.
//
// Policy for malformed input: a bad line (short, text or NaN/inf in a number field, time
// not increasing, truncated last line) is skipped and counted, one summary per file or
// stream in Recording::problems; a stream is never reordered or shifted. More than
// SkipCounter::kMaxSkippedFraction (10%) bad lines in a stream, an empty or unknown source,
// or a missing accelerometer stream throw FormatError naming the file and line.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/recording.hpp"

namespace pdr::protocol {

/// One file of a recording: `name` relative to the recording's root (for a single-file
/// recording, the file's own name), and its whole content.
struct SourceFile {
  std::string name;
  std::string content;
};

/// What a recording was read from: a folder of files (tyrex-attitude, oxford-steps) or
/// a single file (IPIN logfile, pdr-recording).
struct Source {
  std::string name;  // folder or file name, for messages and Recording::name
  bool is_folder = false;
  std::vector<SourceFile> files;

  /// The file with this exact name, or nullptr.
  const SourceFile* find(std::string_view file_name) const;
};

/// Malformed input that cannot be skipped: names the file and, where there is one, the line.
struct FormatError : std::runtime_error {
  FormatError(std::string file, std::size_t line, const std::string& message);
  std::string file;
  std::size_t line;  // 1-based; 0 when the error is not about one line
};

inline constexpr const char* kTyrexAttitude = "tyrex-attitude";
inline constexpr const char* kOxfordSteps = "oxford-steps";
inline constexpr const char* kIpinLogfile = "ipin-logfile";
inline constexpr const char* kPdrRecording = "pdr-recording";

/// "tyrex-attitude", "oxford-steps", "ipin-logfile" or "pdr-recording", from the file names
/// of a folder or the first lines of a file; throws FormatError for anything else.
std::string detect_format(const Source& source);

/// Detects the format and parses it. Recoverable problems (one bad line among many) are
/// skipped, counted and described in Recording::problems; unrecoverable ones throw.
Recording parse_recording(const Source& source);

/// An IPIN logfile reading line: a four-character type code ('A'-'Z', '0'-'9') and ';'.
bool is_ipin_reading_line(std::string_view line);

/// The importers behind parse_recording, one per format (protocol/<format>.cpp).
Recording parse_tyrex_attitude(const Source& folder);
Recording parse_oxford_steps(const Source& folder);
Recording parse_ipin_logfile(const SourceFile& file);
Recording parse_pdr_recording(const SourceFile& file);

/// Any recording in the project's own format (protocol/RECORDING_FORMAT.md); numbers are
/// written in their shortest exact form, so parse_pdr_recording gives back the same values.
/// Recording::problems are not written (they belong to the parse that found them).
std::string serialize_pdr_recording(const Recording& recording);

}  // namespace pdr::protocol
