#pragma once
// Shared tokenizer of the text recording formats: lines with their numbers, fields, strict
// numbers, and the bounded bookkeeping of skipped lines (one summary per file or stream,
// never one string per bad line).

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdr::protocol {

/// One line of a text file, without its line terminator ("\n" or "\r\n").
struct TextLine {
  std::string_view text;
  std::size_t number = 0;   // 1-based
  bool terminated = false;  // false only for a last line that has no newline (maybe truncated)
};

/// Iterates over the lines of a whole file's content.
class LineReader {
 public:
  explicit LineReader(std::string_view content) : rest_(content) {}
  /// The next line, or nullopt at the end of the content.
  std::optional<TextLine> next();

 private:
  std::string_view rest_;
  std::size_t number_ = 0;
};

/// Fields separated by one `separator` character each (empty fields kept), each trimmed of
/// surrounding spaces and tabs. `out` is reused between lines to avoid reallocation.
void split_fields(std::string_view line, char separator, std::vector<std::string_view>& out);
/// Fields separated by runs of spaces or tabs (no empty fields).
void split_whitespace(std::string_view line, std::vector<std::string_view>& out);
/// `text` without leading and trailing spaces, tabs and carriage returns.
std::string_view trim(std::string_view text);

/// Strict numbers: the whole field must be the number (no trailing junk, no leading '+'),
/// and a double must be finite. Return nullopt otherwise.
std::optional<double> parse_double(std::string_view field);
std::optional<std::int64_t> parse_int64(std::string_view field);

/// Why a line was skipped. The texts are constants so that counting them stays bounded.
namespace skip_reason {
inline constexpr const char* kFieldCount = "wrong number of fields";
inline constexpr const char* kNotANumber = "not a finite number";
inline constexpr const char* kTruncated = "truncated last line";
inline constexpr const char* kTimeBackwards = "time not increasing (sample dropped)";
inline constexpr const char* kOutOfRange = "value out of range";
inline constexpr const char* kUnknownCode = "unknown sensor code";
}  // namespace skip_reason

/// Counts the lines of one stream (a file, or one sensor type of a logfile) and the ones
/// skipped, by reason, keeping only the first occurrence of each reason.
class SkipCounter {
 public:
  /// Tolerated skipped lines: at most this fraction of the stream's lines (but always one,
  /// so that a single truncated last line never loses a recording).
  static constexpr double kMaxSkippedFraction = 0.10;

  /// `file` names the file in messages; `stream` (may be empty) the sensor type within it.
  SkipCounter(std::string file, std::string stream = {});

  void accept() { ++lines_; }
  /// A skipped line; `reason` is one of skip_reason, `detail` (may be empty) a short example.
  void skip(const TextLine& line, const char* reason, std::string_view detail = {});
  /// A data line whose number fields failed: truncated if it is the unterminated last line.
  void skip_malformed(const TextLine& line, const char* reason, std::string_view detail = {});

  std::size_t lines() const { return lines_; }
  std::size_t skipped() const { return skipped_; }

  /// Appends one summary to `problems` if lines were skipped; throws FormatError (at the first
  /// skipped line) if more were skipped than tolerated.
  void report(std::vector<std::string>& problems) const;

 private:
  struct Occurrence {
    std::size_t count = 0;
    std::size_t first_line = 0;
    std::string first_detail;
  };
  std::string file_;
  std::string stream_;
  std::size_t lines_ = 0;  // all data lines, accepted or skipped
  std::size_t skipped_ = 0;
  std::size_t first_skipped_line_ = 0;
  std::map<std::string_view, Occurrence> by_reason_;
};

/// Appends `sample` unless its time is not after the last one's (then counts the skip):
/// a stream is never reordered or shifted.
template <class Sample>
void push_in_order(std::vector<Sample>& stream, const Sample& sample, const TextLine& line, SkipCounter& counter) {
  if (!stream.empty() && !(sample.t_s > stream.back().t_s)) {
    counter.skip(line, skip_reason::kTimeBackwards);
    return;
  }
  counter.accept();
  stream.push_back(sample);
}

/// Calls on_row(line, numbers) for every non-blank line of `content` that holds exactly
/// `columns` numbers separated by `separator` (' ' means runs of spaces or tabs); skips and
/// counts the others. With `has_header`, the first non-blank line is passed over.
/// on_row decides whether to accept() or skip() the line.
template <class OnRow>
void for_each_number_row(std::string_view content, char separator, std::size_t columns, bool has_header,
                         SkipCounter& counter, OnRow&& on_row) {
  LineReader reader(content);
  std::vector<std::string_view> fields;
  std::vector<double> numbers(columns);
  bool header_pending = has_header;
  while (auto line = reader.next()) {
    if (trim(line->text).empty()) continue;
    if (header_pending) {
      header_pending = false;
      continue;
    }
    if (separator == ' ') {
      split_whitespace(line->text, fields);
    } else {
      split_fields(line->text, separator, fields);
    }
    if (fields.size() != columns) {
      counter.skip_malformed(*line, skip_reason::kFieldCount, line->text);
      continue;
    }
    bool ok = true;
    for (std::size_t i = 0; i < columns && ok; ++i) {
      const auto value = parse_double(fields[i]);
      ok = value.has_value();
      if (ok) numbers[i] = *value;
    }
    if (!ok) {
      counter.skip_malformed(*line, skip_reason::kNotANumber, line->text);
      continue;
    }
    on_row(*line, numbers);
  }
}

}  // namespace pdr::protocol
