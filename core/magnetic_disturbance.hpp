#pragma once
// Magnetic disturbance: steel, machines and magnets change the field's strength and its dip
// (inclination) angle; the earth's field has one strength and one dip over a building. A
// stride whose calibrated field departs from the reference in either is disturbed, and its
// magnetic heading is not trusted.

#include <Eigen/Core>
#include <optional>

namespace pdr {

/// The undisturbed field where the user walks: from the magnetometer calibration (field
/// strength = the fitted sphere's radius) and a clean stretch (dip), or a geomagnetic model.
struct MagneticReference {
  double field_ut = 0;  // microtesla
  double dip_rad = 0;   // radians below horizontal (positive in the northern hemisphere)

  template <class A>
  void visit_state(A& a) {
    a(field_ut, dip_rad);
  }
};

/// Strength and dip of one calibrated field reading, given the up direction (same axes).
/// nullopt when either vector is zero or not finite.
struct FieldGeometry {
  double field_ut = 0;
  double dip_rad = 0;

  template <class A>
  void visit_state(A& a) {
    a(field_ut, dip_rad);
  }
};
std::optional<FieldGeometry> field_geometry(const Eigen::Vector3d& mag_ut, const Eigen::Vector3d& up);

struct MagneticDisturbanceSettings {
  double max_field_deviation_ut = 5.0;  // microtesla off the reference strength
  double max_dip_deviation_rad = 0.09;  // radians (about 5 degrees) off the reference dip
};
inline constexpr MagneticDisturbanceSettings kDefaultMagneticDisturbanceSettings{};

class MagneticDisturbance {
 public:
  struct Assessment {
    double field_deviation_ut = 0;  // |field - reference|, microtesla
    double dip_deviation_rad = 0;   // |dip - reference|, radians
    double severity = 0;            // the larger deviation over its threshold; > 1 = disturbed
    bool disturbed = false;
  };

  explicit MagneticDisturbance(const MagneticReference& reference,
                               const MagneticDisturbanceSettings& settings = kDefaultMagneticDisturbanceSettings)
      : reference_(reference), settings_(settings) {}

  const MagneticReference& reference() const { return reference_; }
  void set_reference(const MagneticReference& reference) { reference_ = reference; }
  /// A stride's mean field strength and dip against the reference.
  Assessment assess(const FieldGeometry& stride) const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(reference_);
  }

 private:
  MagneticReference reference_;
  MagneticDisturbanceSettings settings_;
};

}  // namespace pdr
