#pragma once
// A strict JSON reader that hands each value to a handler as it reads it (SAX style), for
// the ingest batch: pdrd's hottest parse. It accepts exactly what nlohmann::json::parse
// accepts (RFC 8259: UTF-8 checked, \u escapes and surrogate pairs decoded, a leading BOM
// skipped, nothing but whitespace after the value; numbers that overflow a double refused),
// and is checked against it on mutated documents. Numbers are read with std::from_chars, a
// string is decoded once into a buffer that is reused: nlohmann's lexer spent most of the
// time of a batch copying number characters and calling strtod.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace pdr::protocol {

class JsonHandler {
 public:
  virtual ~JsonHandler() = default;
  /// null, true or false.
  virtual void literal() = 0;
  /// `is_unsigned`: written without sign, fraction or exponent and below 2^64 (then
  /// `unsigned_value` is exact). Integers of a double's range may round (as any parser).
  virtual void number(double value, bool is_unsigned, std::uint64_t unsigned_value) = 0;
  /// Decoded; the handler may move from it.
  virtual void string(std::string& value) = 0;
  virtual void key(std::string& name) = 0;
  virtual void start_container(bool object) = 0;
  virtual void end_container() = 0;
};

/// Nesting deeper than this is refused before any JSON tree is built from untrusted text:
/// a tree that deep is never a real message, and serializing it would recurse that deep.
inline constexpr std::size_t kMaxJsonDepth = 32;

/// True when no array or object in `text` nests deeper than `max_depth` (strings skipped,
/// escapes included). Says nothing else about validity: a quick scan run before parsing.
bool json_depth_at_most(std::string_view text, std::size_t max_depth = kMaxJsonDepth);

/// False for anything that is not one JSON value (the handler has then seen a prefix of it).
/// Nesting has no limit but memory (one bit per level: no recursion).
bool read_json(std::string_view text, JsonHandler& handler);

}  // namespace pdr::protocol
