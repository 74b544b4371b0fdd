// The headers of a 30 Hz camera, for node tests that push frames by hand.
#pragma once

#include <cstdint>

#include "rgbdflow/graph/message.hpp"

namespace rgbdflow::test {

/// The header of frame `seq` of a 30 Hz camera.
inline Header camera_header(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'333'333;
  h.frame_id = "camera";
  return h;
}

}  // namespace rgbdflow::test
