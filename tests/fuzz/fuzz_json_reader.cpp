// The streaming JSON reader under the batch parser (protocol/json_events.hpp) promises to take
// exactly what nlohmann::json::parse takes: both read every input here, and they must agree on
// whether it is JSON and, when it is, on the document (rebuilt from the reader's callbacks).
#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "protocol/json_events.hpp"

using namespace pdr;
using nlohmann::json;

namespace {

// Builds the document from the callbacks, as nlohmann's own DOM parser does (a repeated key:
// the last value wins).
class Builder : public protocol::JsonHandler {
 public:
  void literal() override { put(json()); }  // the kind of literal is not reported
  void number(double value, bool is_unsigned, std::uint64_t unsigned_value) override {
    put(is_unsigned ? json(unsigned_value) : json(value));
  }
  void string(std::string& value) override { put(json(value)); }
  void key(std::string& name) override { key_ = name; }
  void start_container(bool object) override {
    json* at = put(object ? json::object() : json::array());
    stack_.push_back(at);
  }
  void end_container() override { stack_.pop_back(); }
  json root;

 private:
  json* put(json value) {
    if (stack_.empty()) {
      root = std::move(value);
      return &root;
    }
    json& parent = *stack_.back();
    if (parent.is_object()) return &(parent[key_] = std::move(value));
    parent.push_back(std::move(value));
    return &parent.back();
  }
  std::vector<json*> stack_;
  std::string key_;
};

// nlohmann's document with every literal made null, as Builder reports them.
void nullify_literals(json& j) {
  if (j.is_boolean()) j = nullptr;
  if (j.is_structured()) {
    for (auto& child : j) nullify_literals(child);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = fuzz::as_text(data, size);
  // nlohmann's lexer takes a NUL byte between tokens for the end of the input ("1\0x" is 1),
  // where read_json, as RFC 8259, refuses any NUL outside a string (and inside one it must be
  // escaped). So nlohmann's answer is compared with read_json's on the text before the first
  // NUL, and read_json must refuse the whole text when it has one.
  const std::string_view before_nul = text.substr(0, text.find('\0'));
  if (before_nul.size() != text.size()) {
    Builder whole;
    fuzz::check(!protocol::read_json(text, whole), "read_json takes a NUL byte");
  }
  Builder builder;
  const bool ours = protocol::read_json(before_nul, builder);
  json theirs = json::parse(text, nullptr, /*allow_exceptions=*/false);
  const bool nlohmann_ok = !theirs.is_discarded();
  if (ours != nlohmann_ok)
    fuzz::fail(ours ? "read_json takes what nlohmann refuses" : "read_json refuses what nlohmann takes");
  if (!ours) return 0;
  nullify_literals(theirs);
  // Numbers compare by value across kinds (nlohmann's ==), so an integer read as a double matches.
  fuzz::check(builder.root == theirs, "read_json and nlohmann read different documents");
  return 0;
}
