#include "protocol/sample_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pdr::protocol {

double DeviceClock::to_seconds(std::int64_t time_ns) {
  if (!origin_ns_) origin_ns_ = time_ns;
  if (rebase_pending_) {
    rebase_pending_ = false;
    // A clock that went on (UTC) keeps its origin; one that started over continues the walk.
    if (static_cast<double>(time_ns - *origin_ns_) / 1e9 <= last_s_) {
      origin_ns_ = time_ns - std::llround((last_s_ + kResumeGapS) * 1e9);
    }
  }
  last_s_ = static_cast<double>(time_ns - *origin_ns_) / 1e9;
  return last_s_;
}

SampleAssembler::SampleAssembler(std::string user, std::string device, std::string session,
                                 const AssemblerSettings& settings)
    : user_(std::move(user)), device_(std::move(device)), session_(std::move(session)), settings_(settings) {}

void SampleAssembler::add(const RawSample& sample) {
  const auto index = static_cast<std::size_t>(sample.sensor);
  if (index >= kStreams || !std::isfinite(sample.t_s) || !sample.value.allFinite()) {
    ++dropped_;
    return;
  }
  Stream& stream = streams_[index];
  stream.queued.push_back(sample);
  stream.newest_t_s = sample.t_s;
  ++held_;
}

void SampleAssembler::take_ready(std::vector<IngestBatch>& out) {
  if (held_ == 0) return;
  double newest = -std::numeric_limits<double>::infinity();
  double earliest_queued = std::numeric_limits<double>::infinity();
  for (const Stream& s : streams_) {
    if (s.newest_t_s) newest = std::max(newest, *s.newest_t_s);
    if (!s.queued.empty()) earliest_queued = std::min(earliest_queued, s.queued.front().t_s);
  }
  double cut = newest;
  for (const Stream& s : streams_) {
    if (s.newest_t_s && *s.newest_t_s >= newest - settings_.max_hold_s) cut = std::min(cut, *s.newest_t_s);
  }
  // Bounded memory whatever the input: beyond kMaxHeldSamples nothing is waited for.
  if (held_ >= kMaxHeldSamples) return release(newest, out);
  const double since = released_until_s_.value_or(earliest_queued);
  if (cut - since >= settings_.batch_period_s || held_ >= kMaxSamplesPerBatch) release(cut, out);
}

void SampleAssembler::take_all(std::vector<IngestBatch>& out) {
  if (held_ > 0) release(std::numeric_limits<double>::infinity(), out);
}

void SampleAssembler::release(double cut, std::vector<IngestBatch>& out) {
  IngestBatch* batch = nullptr;
  for (;;) {
    std::size_t best = kStreams;
    for (std::size_t k = 0; k < kStreams; ++k) {
      const auto& q = streams_[k].queued;
      if (q.empty() || !(q.front().t_s <= cut)) continue;
      if (best == kStreams || q.front().t_s < streams_[best].queued.front().t_s) best = k;
    }
    if (best == kStreams) break;
    if (!batch || batch->samples.size() == kMaxSamplesPerBatch) {
      out.push_back({user_, device_, session_, next_seq_++, "", {}});
      batch = &out.back();
    }
    batch->samples.push_back(streams_[best].queued.front());
    streams_[best].queued.pop_front();
    --held_;
  }
  if (batch) released_until_s_ = std::max(released_until_s_.value_or(cut), std::min(cut, batch->samples.back().t_s));
}

std::string sanitize_id(std::string_view name) {
  std::string out;
  for (char c : name.substr(0, kMaxIdBytes)) {
    const bool ok =
        (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    out += ok ? c : '_';
  }
  return out.empty() ? "unnamed" : out;
}

}  // namespace pdr::protocol
