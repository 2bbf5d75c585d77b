#pragma once
// Reads a recording from disk (a folder or one file) and parses it with protocol/.

#include <filesystem>

#include "core/recording.hpp"

namespace pdr::io {

/// Throws protocol::FormatError (with file and line) or std::runtime_error (I/O).
Recording load_recording(const std::filesystem::path& path);

}  // namespace pdr::io
