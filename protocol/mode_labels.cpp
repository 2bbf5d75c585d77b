#include "protocol/mode_labels.hpp"

#include <algorithm>

#include "protocol/recording_formats.hpp"
#include "protocol/text_lines.hpp"

namespace pdr::protocol {

std::vector<ModeLabelSpan> parse_mode_labels(std::string_view text, const std::string& file_name) {
  std::vector<ModeLabelSpan> spans;
  std::vector<std::size_t> lines;
  std::vector<std::string_view> fields;
  LineReader reader(text);
  while (auto line = reader.next()) {
    const auto body = trim(line->text);
    if (body.empty() || body.front() == '#') continue;
    split_fields(body, ',', fields);
    if (fields.size() != 3 && fields.size() != 4) {
      throw FormatError(file_name, line->number, "expected start_s,end_s,state[,pose]");
    }
    const auto start = parse_double(fields[0]), end = parse_double(fields[1]);
    if (!start || !end) throw FormatError(file_name, line->number, "times must be finite numbers");
    if (!(*start < *end)) throw FormatError(file_name, line->number, "start must be before end");
    const auto state = parse_movement_state(fields[2]);
    if (!state) throw FormatError(file_name, line->number, "unknown movement state '" + std::string(fields[2]) + "'");
    ModeLabelSpan span{*start, *end, *state, std::nullopt};
    if (fields.size() == 4 && !fields[3].empty() && fields[3] != "-") {
      span.pose = parse_pose(fields[3]);
      if (!span.pose) throw FormatError(file_name, line->number, "unknown pose '" + std::string(fields[3]) + "'");
    }
    if (spans.size() >= kMaxLabelSpans) throw FormatError(file_name, line->number, "too many label spans");
    spans.push_back(span);
    lines.push_back(line->number);
  }
  std::vector<std::size_t> order(spans.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return spans[a].start_s < spans[b].start_s; });
  std::vector<ModeLabelSpan> sorted;
  for (std::size_t i : order) {
    if (!sorted.empty() && spans[i].start_s < sorted.back().end_s) {
      throw FormatError(file_name, lines[i], "span overlaps another one");
    }
    sorted.push_back(spans[i]);
  }
  return sorted;
}

}  // namespace pdr::protocol
