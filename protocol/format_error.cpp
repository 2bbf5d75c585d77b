#include "protocol/recording_formats.hpp"

namespace pdr::protocol {

FormatError::FormatError(std::string file_name, std::size_t line_number, const std::string& message)
    : std::runtime_error(file_name + (line_number ? ":" + std::to_string(line_number) : "") + ": " + message),
      file(std::move(file_name)),
      line(line_number) {}

}  // namespace pdr::protocol
