// Crops: a window of the scene camera read at a higher resolution around a point of the table,
// as a robot reads a region of interest of a high-resolution sensor, and the same pixels
// resampled onto the table plane as a top view. The networks see the whole scene at 64–128 px,
// where a 5 cm cube is 3–6 px wide and its yaw cannot be read; a crop of the 128-px camera at 4
// times its resolution shows it about 25 px wide (docs/learning.md, "The yaw from a crop").
//
// The camera of a crop is the scene camera scaled by `factor` and cut to the pixel box that
// covers the square of side `window` (metres) centred on the point, in the horizontal plane
// through it. The top view maps that square to size × size pixels: row 0 is the square's far
// edge (+x, away from the robot), column 0 its left edge (+y), so a solid's yaw (about +z)
// turns it counter-clockwise in the picture.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cmpflow/types/camera.hpp"
#include "cmpflow/types/image.hpp"

namespace cmpflow::common {

struct CropSpec {
  double factor = 4.0;   // the crop's resolution, in multiples of the scene camera's (1..32)
  double window = 0.12;  // side of the square it covers on the table (m)
};

// The camera of the crop around `centre` (base frame). Throws cmpflow::Error when the square
// is not in front of the camera or falls outside its image.
Camera crop_camera(const Camera& camera, const Eigen::Vector3d& centre, const CropSpec& spec);

// The crop's pixels resampled onto the square of side `window` around `centre` in the plane
// z = centre.z(): size × size pixels, RGB (CV_8UC3). Pixels of the square the crop does not
// hold are black.
cv::Mat top_view(const Image& crop, const Eigen::Vector3d& centre, double window, int size);

// Crops of a dataset's demonstrations: per split, one crop per demonstration in the split's
// order, each around `centres[i]` (the target's grasp point, moved by the crop's jitter).
struct CropSet {
  CropSpec spec;
  struct Split {
    std::string name;
    std::vector<Image> crops;
    std::vector<Eigen::Vector3d> centres;
  };
  std::vector<Split> splits;
  // The split called `name`; throws cmpflow::Error naming the splits there are.
  const Split& split(const std::string& name) const;
};

}  // namespace cmpflow::common
