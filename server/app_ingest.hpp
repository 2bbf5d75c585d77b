#pragma once
// Where the phone-app adapters (Sensor Logger over HTTP, HyperIMU over TCP, SensorServer
// over an outgoing WebSocket) hand their readings over: one state per device (its clock
// and its SampleAssembler), batches out to the user's session exactly as a native phone's.
// Any thread; one mutex, taken once per push, line chunk or message. Batches are handed over
// under it, so that each device's reach its session in order (the session may process them
// there and then: see UserSession::ingest).

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>

#include "core/gravity_sign.hpp"
#include "protocol/sample_assembler.hpp"
#include "server/user_session.hpp"

namespace pdr::server {

class SharedState;

/// One app's readings of one device.
struct AppInput {
  Transport transport = Transport::sensor_logger;
  std::string user;         // a valid id
  std::string device;       // a valid id, the key of the device's state
  std::string app_session;  // a valid id; a new one ends the device's previous session
  std::span<const protocol::AppReading> readings;
  /// Numbers the app's messages within app_session (Sensor Logger's messageId): a message
  /// not after the last one taken is a repeat and is not used again.
  std::optional<std::uint64_t> message_id;
  std::string token;  // the phone token it came with (server/shared_state.hpp, admit_live); "" for none
  /// Set where the acceleration's sign is in doubt (Sensor Logger's accelerometer + gravity,
  /// core/gravity_sign.hpp): this input's evidence, and the sign to take where the device's
  /// evidence cannot tell. The first kFramesEvidence of an app session is held back until
  /// its evidence is in; acceleration whose gravity reads down is turned round into
  /// Android's frame, the pipeline's.
  struct GravityDoubt {
    GravitySign evidence;
    int until_decided = 1;
  };
  std::optional<GravityDoubt> gravity_doubt{};
};

class AppIngest {
 public:
  explicit AppIngest(SharedState& state) : state_(state) {}

  enum class Outcome { accepted, duplicate, refused };
  /// Converts the readings' clock, cuts what is complete into batches and hands them to
  /// the user's session, in order. Refused when the user cannot have a session (max-users:
  /// counted). The device's readings must come in each stream's order.
  Outcome ingest(const AppInput& input);
  /// The device's app session ended (connection closed): whatever is held goes out now.
  void end_session(const std::string& device);
  /// end_session for every device (shutdown).
  void end_all();
  /// Hands over what each device holds once it has sent nothing for kIdleFlush: an app that
  /// just stops pushing (Sensor Logger has no connection to close) does not keep its last
  /// readings back until its next session. The device's app session and clock go on.
  void flush_idle(std::chrono::steady_clock::time_point now);
  /// Longer than any app's push interval (Sensor Logger's default is 1 s), so that a
  /// device still sending is never cut between two pushes.
  static constexpr std::chrono::seconds kIdleFlush{5};
  /// Of app time: a verdict on a shorter stretch is wrong now and then where a magnet is near
  /// (tests/dataset/gravity_sign_dataset_test.cpp); positions start this much later.
  static constexpr double kFramesEvidenceS = 5;
  /// Drops every device and its session reference (after the io_context stopped).
  void forget_devices();

 private:
  struct Device {
    protocol::DeviceClock clock;
    std::unique_ptr<protocol::SampleAssembler> assembler;
    std::string app_session;
    std::optional<std::uint64_t> last_message_id;
    std::string user;
    std::shared_ptr<UserSession> session;
    Transport transport = Transport::sensor_logger;  // of the last readings
    std::string token;                               // of the last readings
    std::chrono::steady_clock::time_point last_input;
    // Where the acceleration's sign is in doubt: the app session's evidence, its readings
    // until the evidence is in, then the sign (+1 as sent, -1 turned round).
    GravitySign gravity_evidence;
    int gravity_prior = 1;
    std::vector<protocol::AppReading> held_for_frames;
    int gravity_verdict = 0;
  };
  void hand_over(Device& device, std::vector<protocol::IngestBatch>& batches);
  static void add(Device& device, std::span<const protocol::AppReading> readings, int acceleration_sign);
  /// Decides the sign from what the device's app session has shown, and adds what was held.
  void release_held(Device& device, const std::string& id);

  SharedState& state_;
  std::mutex mutex_;
  std::unordered_map<std::string, Device> devices_;
};

}  // namespace pdr::server
