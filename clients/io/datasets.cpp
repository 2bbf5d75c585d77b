#include "clients/io/datasets.hpp"

#include <cstdlib>

namespace pdr::io {

std::optional<std::filesystem::path> datasets_dir() {
  std::filesystem::path dir = PDR_DEFAULT_DATASETS_DIR;
  if (const char* env = std::getenv("PDR_DATASETS"); env && *env) dir = env;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  return std::filesystem::weakly_canonical(dir, ec);
}

std::filesystem::path source_dir() { return PDR_SOURCE_DIR; }

}  // namespace pdr::io
