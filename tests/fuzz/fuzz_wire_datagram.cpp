// The UDP datagram (protocol/wire_messages.hpp): parse_datagram on any bytes. A random
// datagram almost never carries a right CRC-32, so an input whose first byte is odd is taken
// as a payload and sealed first: then the fuzzer reaches the batch inside the envelope too.
// Whatever parses must come back from serialize_datagram unchanged.
#include "fuzz_support.hpp"
#include "protocol/wire_messages.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto* bytes = reinterpret_cast<const std::byte*>(data);
  std::vector<std::byte> sealed;
  std::span<const std::byte> datagram(bytes, size);
  if (size > 0 && (data[0] & 1) != 0) {
    sealed = seal_datagram(fuzz::as_text(data + 1, size - 1));
    datagram = sealed;
    const auto opened = open_datagram(datagram);
    if (size - 1 + kDatagramHeaderBytes <= kMaxDatagramBytes) {
      fuzz::check(opened && *opened.value == fuzz::as_text(data + 1, size - 1),
                  "open_datagram refuses a sealed payload");
    }
  }
  const auto parsed = parse_datagram(datagram);
  if (!parsed) {
    fuzz::check(parsed.error.code != WireError::ok, "parse_datagram refused without a reason");
    return 0;
  }
  const auto again = serialize_datagram(*parsed.value);
  const auto reparsed = parse_datagram(again);
  if (!reparsed) fuzz::fail("parse_datagram refuses what serialize_datagram wrote:", reparsed.error.detail);
  fuzz::check(reparsed.value->samples.size() == parsed.value->samples.size() &&
                  reparsed.value->seq == parsed.value->seq && reparsed.value->token == parsed.value->token,
              "serialize_datagram + parse_datagram changed the batch");
  return 0;
}
