#pragma once
// For tests that run a `pdr` command in-process and read what it prints.

#include <iostream>
#include <sstream>
#include <string>

namespace pdr::test {

// Sends std::cout to a string while it lives.
class CaptureStdout {
 public:
  CaptureStdout() : previous_(std::cout.rdbuf(out_.rdbuf())) {}
  ~CaptureStdout() { std::cout.rdbuf(previous_); }
  CaptureStdout(const CaptureStdout&) = delete;
  CaptureStdout& operator=(const CaptureStdout&) = delete;
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
  std::streambuf* previous_;
};

}  // namespace pdr::test
