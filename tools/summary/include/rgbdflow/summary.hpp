// The end-of-run summary of `rgbdflow run`: per node steps, messages, rate,
// processing-time percentiles, warnings and state; per edge deliveries, drops, queue
// high-water mark, latency and source lag; late partners and held bursts.
#pragma once

#include <string>

#include "rgbdflow/graph/metrics.hpp"

namespace rgbdflow {

/// Fixed-width table, at most 100 columns for the names of the bundled examples.
[[nodiscard]] std::string summary_table(const MetricsSnapshot& metrics);

}  // namespace rgbdflow
