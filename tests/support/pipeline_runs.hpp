#pragma once
// Running a Pipeline over samples and reading its positions back, shared by the pipeline's
// unit tests (synthetic walks) and its dataset tests (recorded walks), which check the same
// behaviour on different input.

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "core/pipeline.hpp"
#include "protocol/user_calibration_json.hpp"

namespace pdr::test {

inline std::vector<PipelineEvent> run(Pipeline& p, const std::vector<RawSample>& samples) {
  std::vector<PipelineEvent> events;
  for (const auto& s : samples) {
    p.push(s);
    p.poll(events);
  }
  p.finish();
  p.poll(events);
  return events;
}

inline std::vector<PositionEvent> positions(const std::vector<PipelineEvent>& events) {
  std::vector<PositionEvent> out;
  for (const auto& e : events) {
    if (const auto* p = std::get_if<PositionEvent>(&e)) out.push_back(*p);
  }
  return out;
}

inline PipelineSettings holding() {
  PipelineSettings s;
  s.forced_mode = MotionMode{MovementState::Walking, Pose::Holding};
  return s;
}

// What a restart of pdrd does with a clean stop: the walk so far in one pipeline, its state
// into a new one, the rest of the walk there. Every event must be the one of the walk never
// cut, bit for bit, wherever the cut falls.
inline void expect_a_cut_walk_is_the_same(const PipelineSettings& settings, const nlohmann::json& calibration,
                                          const std::vector<RawSample>& samples) {
  Pipeline whole(settings);
  whole.apply_calibration(protocol::parse_user_calibration(calibration));
  const auto want = run(whole, samples);
  ASSERT_GT(positions(want).size(), 20u);

  for (const std::size_t cut : {samples.size() / 3, samples.size() * 2 / 3 + 7}) {
    Pipeline first(settings);
    first.apply_calibration(protocol::parse_user_calibration(calibration));
    std::vector<PipelineEvent> got;
    for (std::size_t i = 0; i < cut; ++i) {
      first.push(samples[i]);
      first.poll(got);
    }
    const std::string state = first.state();
    std::printf("pipeline state at sample %zu of %zu: %zu bytes\n", cut, samples.size(), state.size());
    EXPECT_LT(state.size(), 1u << 20) << "bounded, whatever the length of the walk";
    Pipeline second(settings);
    second.apply_calibration(protocol::parse_user_calibration(calibration));
    second.resume(state);
    EXPECT_EQ(second.state(), state);
    for (std::size_t i = cut; i < samples.size(); ++i) {
      second.push(samples[i]);
      second.poll(got);
    }
    second.finish();
    second.poll(got);

    ASSERT_EQ(got.size(), want.size()) << "cut at sample " << cut;
    const auto a = positions(got), b = positions(want);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].t_s, b[i].t_s) << i;
      EXPECT_EQ(a[i].east_m, b[i].east_m) << i;
      EXPECT_EQ(a[i].north_m, b[i].north_m) << i;
      EXPECT_EQ(a[i].heading_deg, b[i].heading_deg) << i;
      EXPECT_EQ(a[i].length_m, b[i].length_m) << i;
      EXPECT_EQ(a[i].mode, b[i].mode) << i;
      EXPECT_EQ(a[i].heading_sigma_deg, b[i].heading_sigma_deg) << i;
    }
    EXPECT_EQ(second.diagnostics().gyro_iron.offset_ut, whole.diagnostics().gyro_iron.offset_ut);
    EXPECT_EQ(second.diagnostics().samples_in, whole.diagnostics().samples_in);
  }
}

}  // namespace pdr::test
