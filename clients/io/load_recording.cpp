#include "clients/io/load_recording.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "protocol/recording_formats.hpp"

namespace pdr::io {

namespace {

namespace fs = std::filesystem;

// Larger files are refused rather than read into memory (the biggest real one is ~10 MiB).
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{1} << 30;

protocol::SourceFile read_file(const fs::path& path, const std::string& name) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw std::runtime_error(path.string() + ": " + ec.message());
  if (size > kMaxFileBytes) throw std::runtime_error(path.string() + ": file too large");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  protocol::SourceFile file{name, std::string(size, '\0')};
  in.read(file.content.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) throw std::runtime_error(path.string() + ": read failed");
  return file;
}

}  // namespace

Recording load_recording(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw std::runtime_error(path.string() + ": no such file or folder");
  protocol::Source source;
  const fs::path normal = path.lexically_normal();
  source.name = (normal.has_filename() ? normal : normal.parent_path()).filename().string();
  source.is_folder = fs::is_directory(status);
  if (source.is_folder) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) source.files.push_back(read_file(f, f.filename().string()));
  } else {
    source.files.push_back(read_file(path, source.name));
  }
  return protocol::parse_recording(source);
}

}  // namespace pdr::io
