# Turns every file of INPUT_DIR into a string in the C++ source OUTPUT, so that pdrd serves
# the dashboard without reading anything from disk (an installed binary needs no path).
# Run at build time: cmake -DINPUT_DIR=... -DOUTPUT=... -P embed_files.cmake
# The source defines pdr::server::embedded_files() (server/static_files.hpp).
if(NOT INPUT_DIR OR NOT OUTPUT)
  message(FATAL_ERROR "embed_files.cmake: set INPUT_DIR and OUTPUT")
endif()
file(GLOB names RELATIVE "${INPUT_DIR}" "${INPUT_DIR}/*")
list(SORT names)
set(rows "")
foreach(name IN LISTS names)
  if(IS_DIRECTORY "${INPUT_DIR}/${name}" OR name MATCHES "^\\.")  # editors' hidden files stay out
    continue()
  endif()
  if(NOT name MATCHES "^[A-Za-z0-9._-]+$")
    message(FATAL_ERROR "embed_files.cmake: ${name}: file names are [A-Za-z0-9._-]")
  endif()
  file(READ "${INPUT_DIR}/${name}" hex HEX)
  file(SIZE "${INPUT_DIR}/${name}" size)
  file(SHA256 "${INPUT_DIR}/${name}" hash)
  string(SUBSTRING "${hash}" 0 16 etag)
  # Every byte as \xNN (so any content is safe in a literal), 32 bytes per line.
  string(REPEAT "[0-9a-f]" 64 line_of_hex)
  string(REGEX REPLACE "(${line_of_hex})" "\\1\n" hex "${hex}")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "\\\\x\\1" escaped "${hex}")
  string(REGEX REPLACE "\n$" "" escaped "${escaped}")
  string(REPLACE "\n" "\"\n     \"" escaped "${escaped}")
  string(APPEND rows "    {\"${name}\",\n     std::string_view{\"${escaped}\", ${size}},\n     \"\\\"${etag}\\\"\"},\n")
endforeach()
set(content "// Generated from ${INPUT_DIR} by cmake/embed_files.cmake: do not edit.
#include \"server/static_files.hpp\"

namespace pdr::server {

std::span<const EmbeddedFile> embedded_files() {
  static constexpr EmbeddedFile files[] = {
${rows}  };
  return files;
}

}  // namespace pdr::server
")
file(WRITE "${OUTPUT}" "${content}")
