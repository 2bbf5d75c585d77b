#pragma once
// Runs pdrd until SIGINT or SIGTERM: store, listeners, threads, clean shutdown.

#include "server/config.hpp"

namespace pdr::server {

/// Returns the process exit code. Throws ConfigError, StoreError or
/// boost::system::system_error when it cannot start.
int run_daemon(const Config& config);

}  // namespace pdr::server
