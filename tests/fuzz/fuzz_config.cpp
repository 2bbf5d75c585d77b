// pdrd's config file (server/config.cpp): the input is the file, read through --config as
// pdrd reads it, then checked by validate() and printed by format_config() as --print-config
// does. The parser only reads from a path, so the input is put in a file first: an in-memory
// one of this process's own (memfd), named by its /proc/self/fd path. A file on disk would
// do too, but rewriting one for every input costs far more than parsing it.
#include <sys/mman.h>
#include <unistd.h>

#include <string>

#include "fuzz_support.hpp"
#include "server/config.hpp"

using namespace pdr;
using namespace pdr::server;

namespace {

struct ConfigFile {
  int fd = ::memfd_create("pdrd-fuzz.conf", MFD_CLOEXEC);
  std::string path = "/proc/self/fd/" + std::to_string(fd);
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ConfigFile file;
  fuzz::check(file.fd >= 0, "memfd_create failed");
  fuzz::check(::ftruncate(file.fd, 0) == 0 && ::pwrite(file.fd, data, size, 0) == static_cast<ssize_t>(size),
              "cannot write the config file");
  const char* argv[] = {"pdrd", "--config", file.path.c_str()};
  const char* const environment[] = {nullptr};
  CommandLine line;
  try {
    line = parse_command_line(3, argv, environment);
  } catch (const ConfigError&) {
    return 0;
  }
  const Config& config = line.config;
  const std::string printed = format_config(config);
  try {
    validate(config);
  } catch (const ConfigError&) {
    return 0;
  }
  // What the daemon derives from a valid config at start-up.
  for (const auto& entry : config.sensorserver_phones) parse_sensor_server_phone(entry);
  for (const auto& entry : config.device_users) {
    const auto device = entry.substr(0, entry.find('='));
    user_for_device(config, device);
    hyperimu_format_for(config, device);
  }
  return 0;
}
