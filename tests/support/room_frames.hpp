// Test helpers for the plane and quality nodes: synthetic room frames as the
// synthetic_rgbd node renders them (and camera_header.hpp's 30 Hz headers).
#pragma once

#include <cstdint>
#include <vector>

#include "camera_header.hpp"
#include "rgbdflow/synthetic/source.hpp"

namespace rgbdflow::test {

/// Room frames 0, step, 2 step, ...: colour, noisy depth, exact pose.
inline std::vector<RgbdFrame> room_frames(int n, int step = 10) {
  synth::Source source(synth::SourceOptions{});  // the room, with the node's defaults
  std::vector<RgbdFrame> out;
  for (int k = 0; k < n; ++k) out.push_back(source.render(k * step).frame);
  return out;
}

}  // namespace rgbdflow::test
