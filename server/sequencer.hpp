#pragma once
// Puts one phone session's batches back in sequence order. The phone numbers its batches
// (seq); UDP may lose, duplicate or reorder them, WebSocket only repeats them after a
// reconnect. Batches are released strictly in seq order; a gap is waited for while fewer
// than `window` later batches are held, then counted as lost and skipped. A seq further
// ahead than `max_jump` is refused: one absurd number must not make every later batch old.

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace pdr::server {

template <class Batch>
class Sequencer {
 public:
  enum class Verdict {
    released,    // this batch (and maybe held ones after it) is in `ready`
    held,        // arrived early; kept until the gap before it fills or is given up
    duplicate,   // already released, or older than a gap already given up
    held_again,  // a copy of a batch held: the held one is answered when it is released
    refused,     // more than max_jump ahead of the next expected seq: not taken
  };

  struct Counters {
    std::uint64_t released = 0;
    std::uint64_t duplicates = 0;
    std::uint64_t lost = 0;       // sequence numbers never received and skipped
    std::uint64_t reordered = 0;  // released after being held
  };

  Sequencer(std::size_t window, std::uint64_t max_jump) : window_(window == 0 ? 1 : window), max_jump_(max_jump) {}

  /// Offers batch `seq`; appends whatever can now be processed, in order, to `ready`.
  /// `reliable` (WebSocket): nothing is in flight behind it, so a gap is lost at once.
  Verdict offer(std::uint64_t seq, Batch batch, bool reliable, std::vector<Batch>& ready) {
    if (!started_) {
      started_ = true;
      next_ = seq;  // a phone may start anywhere (e.g. continuing after a daemon restart)
    }
    if (seq < next_) {
      ++counters_.duplicates;
      return Verdict::duplicate;
    }
    if (seq - next_ > max_jump_) return Verdict::refused;
    if (held_.count(seq)) return Verdict::held_again;
    if (seq == next_ || reliable) {
      skip_to(seq, ready);
      ready.push_back(std::move(batch));
      ++counters_.released;
      next_ = seq + 1;
      release_consecutive(ready);
      return Verdict::released;
    }
    held_.emplace(seq, std::move(batch));
    if (held_.size() >= window_) {  // waited long enough: give the gap up
      skip_to(held_.begin()->first, ready);
      release_consecutive(ready);
    }
    return Verdict::held;
  }

  /// Continues a sequence saved earlier: batches below `next` are duplicates.
  void resume_at(std::uint64_t next, const Counters& counters) {
    started_ = true;
    next_ = next;
    counters_ = counters;
  }

  /// Gives every gap up and releases all held batches (idle session, shutdown).
  void flush(std::vector<Batch>& ready) {
    while (!held_.empty()) {
      skip_to(held_.begin()->first, ready);
      release_consecutive(ready);
    }
  }

  std::uint64_t next_seq() const { return next_; }
  std::size_t held() const { return held_.size(); }
  const Counters& counters() const { return counters_; }

 private:
  // Everything below `seq` that is not held is lost; held batches below it are released.
  void skip_to(std::uint64_t seq, std::vector<Batch>& ready) {
    while (!held_.empty() && held_.begin()->first < seq) {
      auto it = held_.begin();
      counters_.lost += it->first - next_;
      next_ = it->first + 1;
      ready.push_back(std::move(it->second));
      ++counters_.released;
      ++counters_.reordered;
      held_.erase(it);
    }
    if (seq > next_) {
      counters_.lost += seq - next_;
      next_ = seq;
    }
  }

  void release_consecutive(std::vector<Batch>& ready) {
    for (auto it = held_.begin(); it != held_.end() && it->first == next_; it = held_.begin()) {
      ready.push_back(std::move(it->second));
      ++counters_.released;
      ++counters_.reordered;
      ++next_;
      held_.erase(it);
    }
  }

  std::size_t window_;
  std::uint64_t max_jump_;
  bool started_ = false;
  std::uint64_t next_ = 0;
  std::map<std::uint64_t, Batch> held_;
  Counters counters_;
};

}  // namespace pdr::server
