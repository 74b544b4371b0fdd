// MetricsSnapshot -> rgbdflow::msgs::Telemetry -> TelemetryRecord (internal).
#pragma once

#include <vector>

#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/dds/monitor.hpp"
#include "rgbdflow/graph/metrics.hpp"
#include "rgbdflow_msgs/Telemetry.h"

namespace rgbdflow::dds {

struct TelemetryIdentity {
  std::string graph_file;
  std::string host;
  int pid = 0;
};

void to_telemetry(const MetricsSnapshot& snapshot, const std::vector<TopicStats>& topics,
                  const TelemetryIdentity& id, msgs::Telemetry& out);
TelemetryRecord to_record(const msgs::Telemetry& in);

}  // namespace rgbdflow::dds
