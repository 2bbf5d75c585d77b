#include "core/site.hpp"

#include <algorithm>

namespace pdr {

const SiteFloor* Site::floor(int number) const {
  const auto it = std::find_if(floors.begin(), floors.end(), [&](const SiteFloor& f) { return f.number == number; });
  return it == floors.end() ? nullptr : &*it;
}

}  // namespace pdr
