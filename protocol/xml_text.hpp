#pragma once
// Text placed in XML (GPX, SVG): the five characters XML reserves, escaped, so a user's or a
// plot's name can never end an element or an attribute.

#include <string>
#include <string_view>

namespace pdr::protocol {

std::string xml_text(std::string_view text);

}  // namespace pdr::protocol
