#pragma once
// What a parser says when it refuses: tests assert the text of the std::invalid_argument a
// call throws, so that a refusal names what is wrong.

#include <stdexcept>
#include <string>

namespace pdr::test {

/// The text of the std::invalid_argument `call()` throws; "accepted" when it throws nothing.
template <class Call>
std::string refusal_of(Call&& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace pdr::test
