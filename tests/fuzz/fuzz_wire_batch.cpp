// The WebSocket ingest batch (protocol/wire_messages.hpp): parse_batch on any bytes, and for
// every batch it takes, serialize_batch must write one that parses back to the same batch
// (phones and `pdr replay` send what serialize_batch writes).
#include "fuzz_support.hpp"
#include "protocol/wire_messages.hpp"

using namespace pdr;
using namespace pdr::protocol;

namespace {

bool same_batch(const IngestBatch& a, const IngestBatch& b) {
  if (a.user != b.user || a.device != b.device || a.session != b.session || a.seq != b.seq || a.token != b.token ||
      a.samples.size() != b.samples.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const RawSample &x = a.samples[i], &y = b.samples[i];
    if (x.sensor != y.sensor || !fuzz::same(x.t_s, y.t_s) || !fuzz::same(x.value, y.value)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parsed = parse_batch(fuzz::as_text(data, size));
  if (!parsed) {
    fuzz::check(parsed.error.code != WireError::ok, "parse_batch refused without a reason");
    return 0;
  }
  const IngestBatch& batch = *parsed.value;
  fuzz::check(valid_id(batch.user) && valid_id(batch.device) && valid_id(batch.session) &&
                  (batch.token.empty() || valid_id(batch.token)),
              "parse_batch took an invalid id");
  fuzz::check(batch.samples.size() <= kMaxSamplesPerBatch, "parse_batch took more samples than the limit");
  for (const auto& s : batch.samples) {
    fuzz::check(std::isfinite(s.t_s) && s.value.allFinite(), "parse_batch took a non-finite sample");
  }
  const std::string again = serialize_batch(batch);
  const auto reparsed = parse_batch(again);
  if (!reparsed) fuzz::fail("parse_batch refuses what serialize_batch wrote:", reparsed.error.detail);
  fuzz::check(same_batch(batch, *reparsed.value), "serialize_batch + parse_batch changed the batch");
  return 0;
}
