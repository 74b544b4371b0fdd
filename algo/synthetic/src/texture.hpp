// Internal: the procedural texture table of the synthetic renderer: a tileable grey
// pattern (multi-octave value noise under high-contrast shapes) packed with a smooth
// colour variation, with its mip levels.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace rgbdflow::synth {

struct TextureSet {
  static constexpr int kLog2Size = 11;  ///< table of 2048 x 2048 texels
  /// CV_8UC4 per texel: B, G, R of the colour variation (mean 128) and the grey
  /// pattern; level l is (2048 >> l)^2 texels (2x2 box averages), l = 0..9.
  std::vector<cv::Mat> levels;
};

/// Deterministic (fixed internal seed): the same surfaces look the same in every run.
TextureSet make_textures();

/// The one immutable table shared by all renderers of the process (built on first
/// use, ~0.2 s and 21 MB, kept for the process lifetime).
std::shared_ptr<const TextureSet> shared_textures();

}  // namespace rgbdflow::synth
