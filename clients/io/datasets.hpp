#pragma once
// Where the shared real recordings are: $PDR_DATASETS, else ../shared/datasets beside the
// source tree. Tools and tests read them from there; they are never copied into the project.

#include <filesystem>
#include <optional>

namespace pdr::io {

/// The datasets folder, or nullopt when it is absent (a user's fresh machine).
std::optional<std::filesystem::path> datasets_dir();

/// The project's source folder (for the shipped default model and fixtures).
std::filesystem::path source_dir();

}  // namespace pdr::io
