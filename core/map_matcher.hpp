#pragma once
// Map matching: a particle filter that keeps a walker's track where the floor plan lets people
// walk. Each particle is one hypothesis of where the walker is, how far the compass's north is
// from the map's, and how much longer the walker's strides are than the stride model says. Each
// stride the pipeline reports moves every particle by its own noisy stride and heading; a
// particle that walks through the building's outline dies, one that walks through a room's
// wall keeps a small weight (plans draw shops closed, their doors are not in them), and
// resampling keeps the living. Walls thus hold a drifting heading or a wrong stride length to
// the corridors the walker must have taken.
//
// The filter keeps its random generator, seeded by the settings, so a replay gives the same
// track every time.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "core/floor_plan.hpp"

namespace pdr {

struct MapMatcherSettings {
  int particles = 1000;  // hypotheses per walker
  // Hypotheses per walker while it has not been found yet (a start without a fix): a floor is
  // tens of thousands of square metres. Once they have converged, resampling keeps `particles`.
  int particles_without_fix = 5000;
  double stride_sigma = 0.10;      // 1-sigma length noise per stride, as a fraction of the stride
  double heading_sigma_deg = 6.0;  // degrees: 1-sigma heading noise per stride
  // Degrees: 1-sigma spread of the compass's north against the map's at the start (declination,
  // a building's steel) and its drift per stride (the heading estimator's slow errors). A
  // mall's wide halls seldom tell a wrong hypothesis from the right one, so the spread is that
  // of the heading estimator's usual error, not of its worst.
  double offset_sigma_deg = 5.0;
  double offset_drift_deg = 0.5;
  // 1-sigma spread of the walker's stride scale at the start, and its drift per stride: kept
  // small for the same reason; the stride model is the user's to calibrate.
  double scale_sigma = 0.05;
  double scale_drift = 0.005;
  // The weight a particle keeps when its stride passes through a room's wall: the doors the
  // plan does not draw. On ms-indoor-site1 about one leg in twenty between surveyed waypoints
  // crosses a shop's wall.
  double door_probability = 0.05;
  // Metres: the estimate has converged when the particles' spread (the root of the trace of
  // their covariance) is below this.
  double converged_spread_m = 3.0;
  // Metres: how far around the last estimate the particles are spread again when every one of
  // them met a wall (the walker is somewhere the filter did not think possible).
  double recovery_spread_m = 3.0;
  // A fix further from the estimate than this many of their joint sigmas (the fix's and the
  // particles' spread) disagrees with the walk. It is then taken (the particles start again
  // around it: the fix is believed over the walk) or, with take_inconsistent_fixes false, left.
  double fix_gate_sigmas = 3.0;
  bool take_inconsistent_fixes = true;
  std::uint64_t seed = 1;
};
inline constexpr MapMatcherSettings kDefaultMapMatcherSettings{};

/// What a fix did: weighed the particles by how near each is to it (it agreed with them), or
/// disagreed and was taken or left (MapMatcherSettings::take_inconsistent_fixes).
enum class FixVerdict { taken, inconsistent_taken, inconsistent_left };

struct MatchedPosition {
  Eigen::Vector2d xy{0, 0};  // metres, the plan's frame: the particles' weighted mean
  double spread_m = 0;       // root of the trace of the particles' covariance
  bool converged = false;    // spread_m below the settings' converged_spread_m
  // What the walls taught: the particles' weighted mean stride scale (the walker's strides over
  // the stride model's), and heading offset (degrees, the map's north minus the compass's).
  double stride_scale = 1;
  double heading_offset_deg = 0;
};

class MapMatcher {
 public:
  MapMatcher(std::shared_ptr<const FloorPlan> plan, const MapMatcherSettings& settings = kDefaultMapMatcherSettings);

  /// Starts around a fix: particles normally spread by `sigma_m` around `xy`, none of them across a
  /// wall from it. A non-finite `xy` leaves the filter not started.
  void start_at(const Eigen::Vector2d& xy, double sigma_m);
  /// Starts with no fix: particles spread uniformly over the floor's corridors.
  void start_anywhere();
  bool started() const { return !particles_.empty(); }

  /// One stride (or step) of `length_m` towards `heading_deg` (clockwise from north), as the
  /// pipeline reports it. Ignored before a start, for a non-finite heading, and for a stride that
  /// is negative, not finite or longer than 5 m.
  void on_stride(double length_m, double heading_deg);

  /// A position fix with its 1-sigma uncertainty (a surveyed point, a tap on the map): each
  /// particle's weight is multiplied by the fix's normal density at it. Before a start, the fix
  /// starts the filter around it. A non-finite fix or sigma is left, as inconsistent.
  FixVerdict on_fix(const Eigen::Vector2d& xy, double sigma_m);

  MatchedPosition estimate() const;
  /// Strides after which no particle was left and the filter spread them again.
  std::size_t recoveries() const { return recoveries_; }

 private:
  struct Particle {
    Eigen::Vector2d xy{0, 0};
    double offset_rad = 0;  // added to the pipeline's heading
    double scale = 1;       // multiplies the pipeline's stride
    double weight = 1;
  };

  Eigen::Vector2d corridor_point_near(const Eigen::Vector2d& xy, double sigma_m);
  void restart_around(const Eigen::Vector2d& xy, double sigma_m);
  void draw_start_states(Particle& p);
  void resample();

  std::shared_ptr<const FloorPlan> plan_;
  MapMatcherSettings settings_;
  std::mt19937_64 random_;
  std::vector<Particle> particles_, moved_;
  std::size_t recoveries_ = 0;
};

}  // namespace pdr
