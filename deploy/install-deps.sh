#!/usr/bin/env bash
# Installs the Debian packages pdrd needs. Idempotent, no prompts: when everything asked for is
# already installed it does nothing (no apt-get at all).
#
#   deploy/install-deps.sh                    # build, test and run: everything deploy/test.sh uses
#   deploy/install-deps.sh --no-test-browser  # the same but chromium (deploy/install.sh)
#   deploy/install-deps.sh --daemon           # only what building and running pdrd and pdr needs
#                                             # (deploy/run.sh: PDR_BUILD_TESTS=OFF)
set -euo pipefail
# What CMakeLists.txt REQUIRES with PDR_BUILD_TESTS=OFF: the build tools, Boost (Asio, Beast),
# Eigen, nlohmann-json, libsvm, spdlog, SQLite, OpenSSL, libmosquitto and CLI11.
daemon=(
  cmake ninja-build g++
  libboost1.74-dev
  libeigen3-dev nlohmann-json3-dev libsvm-dev libspdlog-dev libsqlite3-dev libssl-dev libmosquitto-dev
  libcli11-dev
)
# The tests, the benchmarks, the format check and the fuzzers.
tests=(
  make pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format  # tests/check-format.sh
  openssl       # the TLS test makes itself a certificate
  mosquitto     # the MQTT test starts a broker of its own
  clang libclang-rt-14-dev  # tests/fuzz: libFuzzer and the sanitizer runtimes are in clang's runtime package
)
# The dashboard's browser test runs headless Chromium.
browser=(chromium)

case "${1:-}" in
  "") packages=("${daemon[@]}" "${tests[@]}" "${browser[@]}") ;;
  --no-test-browser) packages=("${daemon[@]}" "${tests[@]}") ;;
  --daemon) packages=("${daemon[@]}") ;;
  *)
    echo "usage: deploy/install-deps.sh [--daemon | --no-test-browser]" >&2
    exit 2
    ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "installing: ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
