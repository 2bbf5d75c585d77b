#include "server/app_ingest.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "server/shared_state.hpp"

namespace pdr::server {

namespace {

// The batches' session: the app's, made unique per assembler, so that after a pdrd restart
// a continuing app session (numbered from 0 again by a new assembler) is not taken for
// batches already seen (the user's session resumes its sequence from its snapshot).
std::string batch_session(const std::string& app_session) {
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  return app_session.substr(0, protocol::kMaxIdBytes - 15) + "-" + std::to_string(ms);
}

}  // namespace

AppIngest::Outcome AppIngest::ingest(const AppInput& input) {
  std::vector<protocol::IngestBatch> batches;
  std::lock_guard lock(mutex_);
  const auto refuse = [&] {
    state_.devices().refused(input.device, input.user, input.transport, input.readings.size(),
                             "max-users reached: no session for the user");
    return Outcome::refused;
  };
  auto it = devices_.find(input.device);
  if (it == devices_.end()) {
    if (devices_.size() >= state_.config().max_users) {
      state_.metrics().drop(DropReason::too_many_users);
      return refuse();
    }
    it = devices_.emplace(input.device, Device{}).first;
  }
  Device& device = it->second;
  if (device.assembler && (device.app_session != input.app_session || device.user != input.user)) {
    // The app started a new session: what the old one held goes out first, to its user.
    release_held(device, input.device);
    device.assembler->take_all(batches);
    hand_over(device, batches);
    batches.clear();
    device.assembler.reset();
    device.clock.new_session();
  }
  if (!device.session || device.user != input.user) {
    device.session = state_.session(input.user, true);
    device.user = input.user;
    if (!device.session) return refuse();
  }
  if (!device.assembler) {
    device.assembler =
        std::make_unique<protocol::SampleAssembler>(input.user, input.device, batch_session(input.app_session));
    device.app_session = input.app_session;
    device.last_message_id.reset();
    device.gravity_evidence = {};  // the app's settings may have changed between sessions
    device.gravity_verdict = 0;
  }
  if (input.message_id) {
    if (device.last_message_id && *input.message_id <= *device.last_message_id) {
      state_.metrics().drop(DropReason::duplicate);
      return Outcome::duplicate;
    }
    device.last_message_id = input.message_id;
  }
  device.transport = input.transport;
  device.token = input.token;
  device.last_input = std::chrono::steady_clock::now();
  if (input.gravity_doubt && device.gravity_verdict == 0) {
    device.gravity_evidence.merge(input.gravity_doubt->evidence);
    device.gravity_prior = input.gravity_doubt->until_decided;
    auto& held = device.held_for_frames;
    held.insert(held.end(), input.readings.begin(), input.readings.end());
    const auto [first, last] = std::minmax_element(held.begin(), held.end(),
                                                   [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
    if (static_cast<double>(last->time_ns - first->time_ns) * 1e-9 >= kFramesEvidenceS) {
      release_held(device, input.device);
    }
  } else {
    add(device, input.readings, input.gravity_doubt ? device.gravity_verdict : 1);
  }
  device.assembler->take_ready(batches);
  hand_over(device, batches);
  state_.devices().accepted(input.device, input.user, input.transport, input.readings.size());
  return Outcome::accepted;
}

void AppIngest::end_session(const std::string& device_id) {
  std::vector<protocol::IngestBatch> batches;
  std::lock_guard lock(mutex_);
  const auto it = devices_.find(device_id);
  if (it == devices_.end() || !it->second.assembler) return;
  release_held(it->second, device_id);
  it->second.assembler->take_all(batches);
  hand_over(it->second, batches);
  // The next connection is a new app session, perhaps with a restarted clock.
  it->second.assembler.reset();
  it->second.clock.new_session();
}

void AppIngest::end_all() {
  std::vector<std::string> ids;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, device] : devices_) ids.push_back(id);
  }
  for (const auto& id : ids) end_session(id);
}

void AppIngest::flush_idle(std::chrono::steady_clock::time_point now) {
  std::vector<protocol::IngestBatch> batches;
  std::lock_guard lock(mutex_);
  for (auto& [id, device] : devices_) {
    if (!device.assembler || now - device.last_input < kIdleFlush) continue;
    if (device.assembler->held() == 0 && device.held_for_frames.empty()) continue;
    release_held(device, id);
    device.assembler->take_all(batches);
    hand_over(device, batches);
    batches.clear();
  }
}

void AppIngest::forget_devices() {
  std::lock_guard lock(mutex_);
  devices_.clear();
}

void AppIngest::add(Device& device, std::span<const protocol::AppReading> readings, int acceleration_sign) {
  for (const auto& r : readings) {
    const double turn = r.sensor == SensorType::Accelerometer ? acceleration_sign : 1;
    device.assembler->add({r.sensor, device.clock.to_seconds(r.time_ns), turn * r.value});
  }
}

void AppIngest::release_held(Device& device, const std::string& id) {
  if (device.held_for_frames.empty()) return;
  const auto& origin = state_.config().geo_origin;
  const int verdict = device.gravity_evidence.sign(!origin || origin->lat_deg >= 0);
  device.gravity_verdict = verdict != 0 ? verdict : device.gravity_prior;
  std::string frames = device.gravity_verdict < 0
                           ? "gravity reads down (iOS, Standardise Units & Frames off): acceleration turned round"
                           : "gravity reads up (Android's frame; on iOS, Standardise Units & Frames on): taken as sent";
  frames = verdict != 0
               ? frames + ", by the magnetic dip"
               : frames + ", by default: the magnetic dip could not tell (turn on the calibrated Magnetometer)";
  spdlog::info("{} {}: {} (mean cosine {:.2f} over {} readings)", id, device.user, frames,
               device.gravity_evidence.mean_cosine(), device.gravity_evidence.pairs());
  state_.devices().frames(id, device.user, device.transport, frames);
  add(device, device.held_for_frames, device.gravity_verdict);
  device.held_for_frames.clear();
}

void AppIngest::hand_over(Device& device, std::vector<protocol::IngestBatch>& batches) {
  const auto now = std::chrono::steady_clock::now();
  for (auto& b : batches) {
    b.token = device.token;
    device.session->ingest({std::move(b), device.transport, now, nullptr});
  }
}

}  // namespace pdr::server
