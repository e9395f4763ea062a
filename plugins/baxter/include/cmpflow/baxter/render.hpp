// An episode drawn for a person: a top view (x forward up the page, y left to the left) and a side
// view (x to the right, z up) of the table, the objects (the target outlined), the arm's links at
// the approach's end, the planned tool path (blue) and the executed one (green on success, red
// otherwise), with the verdict and its reason as the caption. Orthographic views, not the scene
// camera: distances along the table read off directly, and nothing hides behind the arm.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/execute.hpp"

namespace cmpflow::baxter {

// A BGR image (width px wide, about 0.6 * width high).
cv::Mat render_episode(const ArmChain& arm, const EpisodeScene& scene,
                       const std::vector<Eigen::Vector3d>& planned, const EpisodeResult& result,
                       int width = 960);

}  // namespace cmpflow::baxter
