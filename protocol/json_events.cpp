#include "protocol/json_events.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace pdr::protocol {

namespace {

class Reader {
 public:
  Reader(std::string_view text, JsonHandler& handler)
      : p_(text.data()), end_(text.data() + text.size()), handler_(handler) {}

  bool document() {
    if (end_ - p_ >= 1 && static_cast<unsigned char>(*p_) == 0xEF) {  // a UTF-8 byte order mark
      if (end_ - p_ < 3 || static_cast<unsigned char>(p_[1]) != 0xBB || static_cast<unsigned char>(p_[2]) != 0xBF) {
        return false;
      }
      p_ += 3;
    }
    if (!values()) return false;
    skip_whitespace();
    return p_ == end_;
  }

 private:
  // Every value of the document, containers kept on an explicit stack: any depth, no recursion.
  bool values() {
    std::vector<bool> open;  // true: an object
    for (;;) {
      skip_whitespace();
      if (p_ == end_) return false;
      if (*p_ == '{' || *p_ == '[') {
        const bool object = *p_++ == '{';
        handler_.start_container(object);
        skip_whitespace();
        if (p_ != end_ && *p_ == (object ? '}' : ']')) {
          ++p_;
          handler_.end_container();
        } else {
          open.push_back(object);
          if (object && !member_key()) return false;
          continue;
        }
      } else if (!scalar()) {
        return false;
      }
      // After a value: the next member or element, or the end of containers.
      for (;;) {
        if (open.empty()) return true;
        skip_whitespace();
        if (p_ == end_) return false;
        const bool object = open.back();
        if (*p_ == ',') {
          ++p_;
          if (object && !member_key()) return false;
          break;
        }
        if (*p_ != (object ? '}' : ']')) return false;
        ++p_;
        open.pop_back();
        handler_.end_container();
      }
    }
  }

  // `"name" :` of an object member.
  bool member_key() {
    skip_whitespace();
    if (p_ == end_ || *p_ != '"' || !string_body()) return false;
    handler_.key(text_);
    skip_whitespace();
    if (p_ == end_ || *p_ != ':') return false;
    ++p_;
    return true;
  }

  bool scalar() {
    switch (*p_) {
      case '"':
        if (!string_body()) return false;
        handler_.string(text_);
        return true;
      case 't': return literal("true");
      case 'f': return literal("false");
      case 'n': return literal("null");
      default: return number();
    }
  }

  bool literal(std::string_view word) {
    if (static_cast<std::size_t>(end_ - p_) < word.size() || std::string_view(p_, word.size()) != word) return false;
    p_ += word.size();
    handler_.literal();
    return true;
  }

  void skip_whitespace() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
  }

  static bool is_digit(char c) { return c >= '0' && c <= '9'; }

  bool number() {
    const char* start = p_;
    const bool negative = *p_ == '-';
    if (negative) ++p_;
    if (p_ == end_ || !is_digit(*p_)) return false;
    // Integer part: 0, or digits not starting with 0 (another digit after a 0 ends the number).
    std::uint64_t magnitude = 0;
    bool overflow = false;
    if (*p_ == '0') {
      ++p_;
    } else {
      for (; p_ != end_ && is_digit(*p_); ++p_) {
        const auto digit = static_cast<std::uint64_t>(*p_ - '0');
        if (magnitude > (UINT64_MAX - digit) / 10) overflow = true;
        magnitude = magnitude * 10 + digit;
      }
    }
    bool integer = true;
    if (p_ != end_ && *p_ == '.') {
      integer = false;
      ++p_;
      if (p_ == end_ || !is_digit(*p_)) return false;
      while (p_ != end_ && is_digit(*p_)) ++p_;
    }
    if (p_ != end_ && (*p_ == 'e' || *p_ == 'E')) {
      integer = false;
      ++p_;
      if (p_ != end_ && (*p_ == '+' || *p_ == '-')) ++p_;
      if (p_ == end_ || !is_digit(*p_)) return false;
      while (p_ != end_ && is_digit(*p_)) ++p_;
    }
    // nlohmann's kinds: an unsigned integer, a negative one that fits int64 (-0 is 0), or a double.
    if (integer && !overflow && !negative) {
      handler_.number(static_cast<double>(magnitude), true, magnitude);
      return true;
    }
    if (integer && !overflow && magnitude <= std::uint64_t{1} << 63) {
      const auto value = magnitude == std::uint64_t{1} << 63 ? INT64_MIN : -static_cast<std::int64_t>(magnitude);
      handler_.number(static_cast<double>(value), false, 0);
      return true;
    }
    double value = 0;
    const auto [ptr, ec] = std::from_chars(start, p_, value);
    if (ec == std::errc::result_out_of_range) {
      // Underflow is a (denormal or zero) number, as strtod gives it; overflow is refused.
      value = std::strtod(std::string(start, p_).c_str(), nullptr);
    } else if (ec != std::errc() || ptr != p_) {
      return false;
    }
    if (!std::isfinite(value)) return false;
    handler_.number(value, false, 0);
    return true;
  }

  static int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  // Four hex digits after "\u"; -1 if not.
  int code_unit() {
    if (end_ - p_ < 4) return -1;
    int v = 0;
    for (int i = 0; i < 4; ++i) {
      const int d = hex_digit(*p_++);
      if (d < 0) return -1;
      v = v * 16 + d;
    }
    return v;
  }

  void append_utf8(std::uint32_t cp) {
    if (cp < 0x80) {
      text_ += static_cast<char>(cp);
    } else if (cp < 0x800) {
      text_ += static_cast<char>(0xC0 | (cp >> 6));
      text_ += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      text_ += static_cast<char>(0xE0 | (cp >> 12));
      text_ += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      text_ += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      text_ += static_cast<char>(0xF0 | (cp >> 18));
      text_ += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      text_ += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      text_ += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  bool escape() {
    if (p_ == end_) return false;
    switch (*p_++) {
      case '"': text_ += '"'; return true;
      case '\\': text_ += '\\'; return true;
      case '/': text_ += '/'; return true;
      case 'b': text_ += '\b'; return true;
      case 'f': text_ += '\f'; return true;
      case 'n': text_ += '\n'; return true;
      case 'r': text_ += '\r'; return true;
      case 't': text_ += '\t'; return true;
      case 'u': break;
      default: return false;
    }
    const int unit = code_unit();
    if (unit < 0 || (unit >= 0xDC00 && unit <= 0xDFFF)) return false;  // a low surrogate alone
    if (unit < 0xD800 || unit > 0xDBFF) {
      append_utf8(static_cast<std::uint32_t>(unit));
      return true;
    }
    // A high surrogate must be followed by an escaped low one.
    if (end_ - p_ < 2 || p_[0] != '\\' || p_[1] != 'u') return false;
    p_ += 2;
    const int low = code_unit();
    if (low < 0xDC00 || low > 0xDFFF) return false;
    append_utf8(0x10000 + ((static_cast<std::uint32_t>(unit) - 0xD800) << 10) +
                (static_cast<std::uint32_t>(low) - 0xDC00));
    return true;
  }

  // `count` continuation bytes, the first within [lo, hi].
  bool continuation(int count, unsigned char lo, unsigned char hi) {
    if (end_ - p_ < count) return false;
    for (int i = 0; i < count; ++i) {
      const auto c = static_cast<unsigned char>(p_[i]);
      if (c < (i == 0 ? lo : 0x80) || c > (i == 0 ? hi : 0xBF)) return false;
    }
    text_.append(p_ - 1, static_cast<std::size_t>(count) + 1);
    p_ += count;
    return true;
  }

  // From the opening quote to past the closing one, decoded into text_.
  bool string_body() {
    ++p_;
    text_.clear();
    for (;;) {
      // The common case: a run of plain ASCII, appended at once.
      const char* run = p_;
      while (p_ != end_ && static_cast<unsigned char>(*p_) >= 0x20 && static_cast<unsigned char>(*p_) < 0x80 &&
             *p_ != '"' && *p_ != '\\') {
        ++p_;
      }
      text_.append(run, static_cast<std::size_t>(p_ - run));
      if (p_ == end_) return false;
      const auto c = static_cast<unsigned char>(*p_++);
      bool ok;
      if (c == '"') {
        return true;
      } else if (c == '\\') {
        ok = escape();
      } else if (c < 0x20) {
        ok = false;  // control characters must be escaped
      } else if (c >= 0xC2 && c <= 0xDF) {
        ok = continuation(1, 0x80, 0xBF);
      } else if (c == 0xE0) {
        ok = continuation(2, 0xA0, 0xBF);
      } else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) {
        ok = continuation(2, 0x80, 0xBF);
      } else if (c == 0xED) {
        ok = continuation(2, 0x80, 0x9F);  // not a surrogate
      } else if (c == 0xF0) {
        ok = continuation(3, 0x90, 0xBF);
      } else if (c >= 0xF1 && c <= 0xF3) {
        ok = continuation(3, 0x80, 0xBF);
      } else if (c == 0xF4) {
        ok = continuation(3, 0x80, 0x8F);  // up to U+10FFFF
      } else {
        ok = false;
      }
      if (!ok) return false;
    }
  }

  const char* p_;
  const char* end_;
  JsonHandler& handler_;
  std::string text_;  // the string or key being read, reused
};

}  // namespace

bool read_json(std::string_view text, JsonHandler& handler) { return Reader(text, handler).document(); }

bool json_depth_at_most(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return false;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return true;
}

}  // namespace pdr::protocol
