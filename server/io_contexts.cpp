#include "server/io_contexts.hpp"

#include <spdlog/spdlog.h>

#include <thread>

namespace pdr::server {

namespace net = boost::asio;

IoContexts::IoContexts(unsigned count) {
  for (unsigned i = 0; i < std::max(1u, count); ++i) {
    // Concurrency hint 1: one thread runs it, so Asio skips waking idle threads.
    contexts_.push_back(std::make_unique<net::io_context>(1));
    keep_running_.push_back(net::make_work_guard(*contexts_.back()));
  }
}

net::io_context& IoContexts::next() {
  return *contexts_[next_.fetch_add(1, std::memory_order_relaxed) % contexts_.size()];
}

net::io_context& IoContexts::of(const net::any_io_executor& executor) {
  const net::execution_context* context = &net::query(executor, net::execution::context);
  for (const auto& c : contexts_) {
    if (static_cast<const net::execution_context*>(c.get()) == context) return *c;
  }
  return control();
}

void IoContexts::run() {
  auto run_one = [](net::io_context& io) {
    for (;;) {
      try {
        io.run();
        return;
      } catch (const std::exception& e) {
        // A handler that throws is a bug, but one user's bad moment must not stop everyone's.
        spdlog::error("handler failed: {}", e.what());
      }
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t i = 1; i < contexts_.size(); ++i) threads.emplace_back(run_one, std::ref(*contexts_[i]));
  run_one(control());
  for (auto& t : threads) t.join();
}

void IoContexts::stop() {
  for (const auto& c : contexts_) c->stop();
}

}  // namespace pdr::server
