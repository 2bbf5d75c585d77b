#pragma once
// Whole-file reads and writes for the tools; errors name the path.

#include <filesystem>
#include <string>

namespace pdr::io {

/// Throws std::runtime_error naming the path when it cannot be read.
std::string read_file(const std::filesystem::path& path);

/// Replaces the file's content; throws std::runtime_error naming the path on failure.
void write_file(const std::filesystem::path& path, const std::string& content);

}  // namespace pdr::io
