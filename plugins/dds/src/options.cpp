// DdsOptions parsing and topic-name rules.
#include <cctype>
#include <cstdlib>
#include <ctime>
#include <stdexcept>

#include "rgbdflow/dds/dds.hpp"

namespace rgbdflow::dds {

DdsOptions DdsOptions::from_map(const std::map<std::string, std::string>& options) {
  DdsOptions o;
  o.domain = default_domain();
  if (auto it = options.find("domain"); it != options.end()) {
    std::size_t used = 0;
    int d = -1;
    try {
      d = std::stoi(it->second, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != it->second.size() || d < 0 || d > 232)
      throw std::invalid_argument("option 'domain': expected an integer in [0, 232], got '" + it->second +
                                  "'");
    o.domain = d;
  }
  if (auto it = options.find("profile"); it != options.end()) {
    o.profile = it->second;
    o.transport = "profile";  // a profile file decides the transport unless one is named
  }
  if (auto it = options.find("profile_name"); it != options.end()) o.profile_name = it->second;
  if (auto it = options.find("transport"); it != options.end()) {
    const std::string& t = it->second;
    if (t != "loopback" && t != "shm" && t != "udp" && t != "default" && t != "profile")
      throw std::invalid_argument(
          "option 'transport': expected loopback, shm, udp, default or profile, got '" + t + "'");
    o.transport = t;
  }
  if (o.transport == "profile" && o.profile.empty())
    throw std::invalid_argument("option 'transport': 'profile' needs option 'profile' (an XML file)");
  if (auto it = options.find("intraprocess"); it != options.end()) {
    const std::string& v = it->second;
    if (v != "off" && v != "user" && v != "full")
      throw std::invalid_argument("option 'intraprocess': expected off, user or full, got '" + v + "'");
    o.intraprocess = v;
  }
  if (auto it = options.find("naming"); it != options.end()) {
    if (it->second != "rgbdflow" && it->second != "ros2")
      throw std::invalid_argument("option 'naming': expected rgbdflow or ros2, got '" + it->second + "'");
    o.naming = it->second;
  }
  return o;
}

namespace {
constexpr std::string_view kIdlPrefix = "rgbdflow::msgs::";
constexpr std::string_view kRos2Prefix = "rgbdflow_msgs::msg::dds_::";
}  // namespace

std::string wire_topic_name(const std::string& naming, const std::string& topic) {
  return naming == "ros2" ? "rt/" + topic : topic;
}

std::string wire_type_name(const std::string& naming, const std::string& idl_name) {
  if (naming != "ros2" || idl_name.rfind(kIdlPrefix, 0) != 0) return idl_name;
  return std::string(kRos2Prefix) + idl_name.substr(kIdlPrefix.size()) + "_";
}

std::string idl_name_of_wire_type(const std::string& wire_type) {
  if (wire_type.rfind(kIdlPrefix, 0) == 0) return wire_type;
  if (wire_type.rfind(kRos2Prefix, 0) == 0 && wire_type.size() > kRos2Prefix.size() + 1 &&
      wire_type.back() == '_')
    return std::string(kIdlPrefix) +
           wire_type.substr(kRos2Prefix.size(), wire_type.size() - kRos2Prefix.size() - 1);
  return "";
}

int default_domain() {
  const char* env = std::getenv("RGBDFLOW_DDS_DOMAIN");
  if (env == nullptr || *env == '\0') return 0;
  char* end = nullptr;
  const long d = std::strtol(env, &end, 10);
  return (*end == '\0' && d >= 0 && d <= 232) ? static_cast<int>(d) : 0;
}

std::string check_topic_name(std::string_view topic, bool allow_reserved) {
  if (topic.empty()) return "is empty";
  if (topic.size() > 200) return "is longer than 200 characters";
  if (!std::isalpha(static_cast<unsigned char>(topic[0]))) return "must start with a letter";
  for (char c : topic) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '/')
      return std::string("contains '") + c + "' (allowed: letters, digits, '_' and '/')";
  }
  if (topic.find("//") != std::string_view::npos) return "contains an empty level '//'";
  if (topic.back() == '/') return "ends with '/'";
  if (!allow_reserved && topic == kTelemetryTopic) return "is reserved for telemetry";
  return "";
}

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace rgbdflow::dds
