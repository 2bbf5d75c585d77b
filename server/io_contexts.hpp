#pragma once
// pdrd's threads: one io_context per thread (Asio's "io_context per core" design). A phone's
// connection and the session it creates live on one thread, so a batch is read, run through
// the pipeline and acknowledged without handing work to another thread or waking one. One
// io_context run by every thread made them wake each other for each posted handler: a tenth
// of pdrd's CPU at 200 phones went to futex calls.

#include <atomic>
#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <cstddef>
#include <memory>
#include <vector>

namespace pdr::server {

class IoContexts {
 public:
  /// `count` io_contexts (at least one), each for one thread.
  explicit IoContexts(unsigned count);
  IoContexts(const IoContexts&) = delete;
  IoContexts& operator=(const IoContexts&) = delete;

  /// The first: listeners, the UDP socket, timers and signals.
  boost::asio::io_context& control() { return *contexts_.front(); }
  /// Round-robin over all: where the next connection goes, or a session no connection asked for.
  boost::asio::io_context& next();
  /// The one `executor` runs on; control() for an executor of none of them.
  boost::asio::io_context& of(const boost::asio::any_io_executor& executor);

  /// Runs every context, one thread each (the calling thread runs control()), until stop().
  /// A handler that throws is logged and its thread goes on.
  void run();
  /// Any thread: every run() returns as soon as its current handler does.
  void stop();

 private:
  using Guard = boost::asio::executor_work_guard<boost::asio::io_context::executor_type>;
  std::vector<std::unique_ptr<boost::asio::io_context>> contexts_;
  std::vector<Guard> keep_running_;  // a context with nothing to do yet must not return
  std::atomic<std::size_t> next_{0};
};

}  // namespace pdr::server
