#pragma once
// The undisturbed field where the user walks, learnt from the walk itself: the median strength
// and the median dip of the latest strides' fields. Magnets and steel change the field near
// them only; over a minute or two of walking most strides see the building's own field, and a
// median ignores the rest. Nothing about the place (a geomagnetic model, a survey) is needed,
// and a calibration that leaves some hard iron over shifts the reference along with the strides.

#include <cstddef>
#include <optional>

#include "core/magnetic_disturbance.hpp"
#include "core/ring_buffer.hpp"

namespace pdr {

struct MagneticReferenceTrackerSettings {
  std::size_t window_strides = 128;  // the latest strides the medians cover (1-2 minutes of walking)
  std::size_t min_strides = 16;      // before this many there is no reference: nothing is flagged
};
inline constexpr MagneticReferenceTrackerSettings kDefaultMagneticReferenceTrackerSettings{};

class MagneticReferenceTracker {
 public:
  explicit MagneticReferenceTracker(
      const MagneticReferenceTrackerSettings& settings = kDefaultMagneticReferenceTrackerSettings);

  void reset() { strides_.clear(); }
  /// One stride's mean field strength and dip (non-finite values are ignored).
  void add(const FieldGeometry& stride);
  /// The medians over the window; nullopt until min_strides strides have been added.
  std::optional<MagneticReference> reference() const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(strides_);
  }

 private:
  MagneticReferenceTrackerSettings settings_;
  RingBuffer<FieldGeometry> strides_;
};

}  // namespace pdr
