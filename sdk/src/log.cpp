// The process-wide warning handler (log.hpp).
#include "rgbdflow/graph/log.hpp"

#include <cstdio>
#include <mutex>

namespace rgbdflow {
namespace {

std::mutex& handler_mutex() {
  static std::mutex m;
  return m;
}

WarningHandler& handler() {
  static WarningHandler h;
  return h;
}

}  // namespace

WarningHandler set_warning_handler(WarningHandler h) {
  std::lock_guard<std::mutex> lock(handler_mutex());
  WarningHandler previous = std::move(handler());
  handler() = std::move(h);
  return previous;
}

void print_warning(const std::string& line) {
  std::lock_guard<std::mutex> lock(handler_mutex());
  if (handler()) {
    handler()(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }
}

}  // namespace rgbdflow
