// What pdrd sends back (protocol/wire_messages.hpp): parse_reply (acks and errors, read by
// phones and `pdr replay`) and parse_events (dashboard events, one or an array, read by
// `pdr load`), on the same bytes. What parses must serialize to something that parses again
// and serializes to the same text.
#include "fuzz_support.hpp"
#include "protocol/wire_messages.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = fuzz::as_text(data, size);
  if (const auto reply = parse_reply(text); reply && reply.value->ack) {
    const Ack& ack = *reply.value->ack;
    const auto back = parse_reply(serialize_ack(ack));
    fuzz::check(back && back.value->ack && back.value->ack->session == ack.session && back.value->ack->seq == ack.seq &&
                    back.value->ack->duplicate == ack.duplicate,
                "serialize_ack + parse_reply changed the ack");
  } else if (reply) {
    const auto back = parse_reply(serialize_error(reply.value->error_code, reply.value->detail, reply.value->seq));
    fuzz::check(back && !back.value->ack && back.value->error_code == reply.value->error_code &&
                    back.value->detail == reply.value->detail && back.value->seq == reply.value->seq,
                "serialize_error + parse_reply changed the error");
  }
  const auto events = parse_events(text);
  if (!events) return 0;
  for (const PushEvent& e : *events.value) {
    const std::string once = serialize_event(e.user, e.event);
    const auto back = parse_event(once);
    if (!back) fuzz::fail("parse_event refuses what serialize_event wrote:", back.error.detail);
    fuzz::check(serialize_event(back.value->user, back.value->event) == once,
                "serialize_event + parse_event changed the event", once);
  }
  return 0;
}
