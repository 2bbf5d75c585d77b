#pragma once
// Importers for every recording format pdr reads, with automatic format detection.
// Pure parsing: the caller reads the bytes (clients/io does) and hands them over here.

#include <cstddef>
#include <stdexcept>
#include <string>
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
};

/// Malformed input that cannot be skipped: names the file and, where there is one, the line.
struct FormatError : std::runtime_error {
  FormatError(std::string file, std::size_t line, const std::string& message);
  std::string file;
  std::size_t line;  // 1-based; 0 when the error is not about one line
};

/// "tyrex-attitude", "oxford-steps", "ipin-logfile" or "pdr-recording"; throws FormatError
/// for anything else.
std::string detect_format(const Source& source);

/// Detects the format and parses it. Recoverable problems (one bad line among many) are
/// skipped, counted and described in Recording::problems; unrecoverable ones throw.
Recording parse_recording(const Source& source);

}  // namespace pdr::protocol
