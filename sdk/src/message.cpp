// The intern table behind FrameId.
#include <mutex>
#include <unordered_set>

#include "rgbdflow/graph/message.hpp"

namespace rgbdflow {

namespace {
struct InternTable {
  std::mutex mu;
  std::unordered_set<std::string> names;
};
InternTable& table() {
  static auto* t = new InternTable();  // never destroyed: FrameIds may outlive statics
  return *t;
}
const std::string* intern(std::string_view name) {
  InternTable& t = table();
  std::lock_guard lk(t.mu);
  return &*t.names.emplace(name).first;  // node-based set: element addresses are stable
}
}  // namespace

const std::string& FrameId::empty_name() {
  static const std::string empty;
  return empty;
}

FrameId::FrameId(std::string_view name) : name_(name.empty() ? nullptr : intern(name)) {}

}  // namespace rgbdflow
