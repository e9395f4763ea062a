// Draws docs/img/scene_contact_sheet.png: 16 sampled scenes (8 cubes, 8 YCB) as the camera sees
// them, each with the target's box and four planned demonstrations (different seeds) on it.
//   scene_contact_sheet <out.png> [image size]
#include <cmpflow/draw/text.hpp>
#include <cmpflow/scene/planner.hpp>
#include <cmpflow/scene/renderer.hpp>
#include <cmpflow/scene/sampler.hpp>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

int main(int argc, char** argv) {
  using namespace cmpflow::scene;
  if (argc < 2) {
    std::cerr << "usage: scene_contact_sheet <out.png> [image size]\n";
    return 2;
  }
  try {
    const int size = argc > 2 ? std::stoi(argv[2]) : 128;
    constexpr int kZoom = 2;
    const std::vector<cv::Scalar> colours = {
        {255, 255, 255}, {255, 60, 60}, {255, 230, 0}, {0, 255, 120}};
    std::vector<cv::Mat> tiles;
    cmpflow::common::TextPainter text;
    for (const std::string set_name : {"cubes", "ycb"}) {
      const ObjectSet set = load_object_set(set_name);
      SamplerConfig scfg;
      scfg.workspace.image_size = size;
      for (std::uint64_t seed = 0; seed < 8; ++seed) {
        const auto s = sample_scene(set, scfg, 100 + seed);
        const auto r = render_scene(s.scene, s.task.target_class, RenderConfig(), seed);
        cv::Mat big;
        cv::resize(r.image.rgb, big, cv::Size(), kZoom, kZoom, cv::INTER_NEAREST);
        const auto& b = r.bbox;
        cv::rectangle(big,
                      cv::Point(static_cast<int>(b[0] * kZoom), static_cast<int>(b[1] * kZoom)),
                      cv::Point(static_cast<int>((b[2] + 1) * kZoom - 1),
                                static_cast<int>((b[3] + 1) * kZoom - 1)),
                      cv::Scalar(0, 255, 255), 1);
        for (int k = 0; k < 4; ++k) {
          const auto d =
              plan_demonstration(s.scene, s.task.target_class, PlannerConfig(), seed * 10 + k);
          draw_trajectory(big, r.image.camera, d.positions, colours[k], 1);
        }
        text.put(big, set_name + " target " + s.task.target_name, cv::Point(4, 12), 11,
                 cv::Scalar(255, 255, 255));
        tiles.push_back(big);
      }
    }
    std::vector<cv::Mat> rows;
    for (int r = 0; r < 4; ++r) {
      cv::Mat row;
      cv::hconcat(std::vector<cv::Mat>(tiles.begin() + 4 * r, tiles.begin() + 4 * r + 4), row);
      rows.push_back(row);
    }
    cv::Mat sheet, bgr;
    cv::vconcat(rows, sheet);
    cv::cvtColor(sheet, bgr, cv::COLOR_RGB2BGR);
    if (!cv::imwrite(argv[1], bgr))
      throw std::runtime_error(std::string("cannot write ") + argv[1]);
    std::cout << "wrote " << argv[1] << " (" << sheet.cols << "x" << sheet.rows << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
