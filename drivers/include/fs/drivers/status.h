// Errors from opening and running hardware (or files standing in for it). Messages are for the
// person at the terminal: they name the device or file and say what to do about it.
#pragma once

#include <cstdio>
#include <string>
#include <utility>

namespace fs::drivers {

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return message_.empty(); }
  const std::string& message() const { return message_; }

 private:
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::string message_;
};

}  // namespace fs::drivers
