// Test helpers for the plane and quality nodes: synthetic room frames as the
// synthetic_rgbd node renders them, and the headers of a 30 Hz camera.
#pragma once

#include <cstdint>
#include <vector>

#include "rgbdflow/graph/message.hpp"
#include "rgbdflow/synthetic/source.hpp"

namespace rgbdflow::test {

/// Room frames 0, step, 2 step, ...: colour, noisy depth, exact pose.
inline std::vector<RgbdFrame> room_frames(int n, int step = 10) {
  synth::Source source(synth::SourceOptions{});  // the room, with the node's defaults
  std::vector<RgbdFrame> out;
  for (int k = 0; k < n; ++k) out.push_back(source.render(k * step).frame);
  return out;
}

/// The header of frame `seq` of a 30 Hz camera.
inline Header camera_header(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33333333;
  h.frame_id = "camera";
  return h;
}

}  // namespace rgbdflow::test
