#pragma once
// Walking sways the body towards the stance foot, so a heading taken over a single step leans
// left on one step and right on the next. A phone held in front or at the ear sways with the
// trunk, and its per-step heading carries that alternation on top of the walk's (on
// tyrex-attitude's NoDist Texting and Phoning walks the filter lowers the pipeline's heading
// error: docs/accuracy.md).
//
// The filter is the shortest one that both removes an alternation exactly and follows a
// steady turn without lag: out_k = (3 h_k + 2 h_{k-1} - h_{k-2}) / 4. A two-step mean also
// removes the alternation but lags a turn by half a step (on Texting, worse than no filter).
// Only consecutive single steps are filtered: an event of two steps (Swinging, Pocket) spans a
// whole sway period already, and a pause or a reversed clock starts the history again.

namespace pdr {

struct StepSwayFilterSettings {
  double max_gap_s = 2.0;  // seconds: steps further apart than this are not one walk
};
inline constexpr StepSwayFilterSettings kDefaultStepSwayFilterSettings{};

class StepSwayFilter {
 public:
  explicit StepSwayFilter(const StepSwayFilterSettings& settings = kDefaultStepSwayFilterSettings);

  void reset();

  /// One position's heading, degrees clockwise from north, at `t_s` over `steps` steps; returns
  /// it filtered, on the input's turn (not wrapped: the caller wraps as it likes). Until three
  /// consecutive single steps have been seen, and for a non-finite heading, the heading is
  /// returned as it is.
  double filter(double t_s, double heading_deg, int steps);

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(previous_deg_, history_, last_t_s_);
  }

 private:
  StepSwayFilterSettings settings_;
  double previous_deg_[2] = {0, 0};  // h_{k-1}, h_{k-2}: the inputs, not the outputs
  int history_ = 0;                  // how many of previous_deg_ are valid
  double last_t_s_ = 0;
};

}  // namespace pdr
