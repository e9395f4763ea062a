#include "cmpflow/scene/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "cmpflow/scene/random.hpp"

namespace cmpflow::scene {
namespace {

using common::Camera;
using common::SceneObject;
using common::Shape;

constexpr int kShift = 4;  // sub-pixel bits for OpenCV's polygon filling
constexpr double kOne = 1 << kShift;
constexpr int kCylinderSides = 32;

struct Light {
  Eigen::Vector3d direction;  // towards the light, unit
  double ambient = 0.45;
  double brightness = 1.0;

  double shade(const Eigen::Vector3d& normal) const {
    return brightness * (ambient + (1.0 - ambient) * std::max(0.0, normal.dot(direction)));
  }
};

cv::Scalar to_scalar(const Eigen::Vector3d& rgb01, double k) {
  auto c = [&](double x) { return std::clamp(x * k, 0.0, 1.0) * 255.0; };
  return cv::Scalar(c(rgb01.x()), c(rgb01.y()), c(rgb01.z()));
}

cv::Point to_fixed(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x() * kOne)),
                   static_cast<int>(std::lround(p.y() * kOne)));
}

class Canvas {
 public:
  Canvas(const Camera& cam, cv::Mat& rgb, cv::Mat& ids) : cam_(cam), rgb_(rgb), ids_(ids) {}

  std::vector<cv::Point> project(const std::vector<Eigen::Vector3d>& pts) const {
    std::vector<cv::Point> out;
    out.reserve(pts.size());
    for (const auto& p : pts) out.push_back(to_fixed(cam_.project(p)));
    return out;
  }

  bool facing(const Eigen::Vector3d& normal, const Eigen::Vector3d& point) const {
    return normal.dot(cam_.position - point) > 0.0;
  }

  void face(const std::vector<Eigen::Vector3d>& pts, const cv::Scalar& colour, int id,
            bool outline) {
    const auto px = project(pts);
    cv::fillConvexPoly(rgb_, px, colour, cv::LINE_AA, kShift);
    cv::fillConvexPoly(ids_, px, cv::Scalar(id + 1), cv::LINE_8, kShift);
    if (outline) {
      cv::polylines(rgb_, px, true, colour * 0.7, 1, cv::LINE_AA, kShift);
    }
  }

  const Camera& cam_;
  cv::Mat& rgb_;
  cv::Mat& ids_;
};

Eigen::Vector3d rotate_yaw(const Eigen::Vector3d& v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// The top face of a cube with its label warped onto it (so the digit follows yaw and perspective).
void draw_label(cv::Mat& rgb, const Camera& cam, const SceneObject& o, const cv::Scalar& face,
                const std::vector<Eigen::Vector3d>& top) {
  constexpr int kPatch = 64;
  cv::Mat patch(kPatch, kPatch, CV_8UC3, face);
  const double lum = (0.299 * face[0] + 0.587 * face[1] + 0.114 * face[2]) / 255.0;
  const cv::Scalar ink = lum < 0.4 ? cv::Scalar(240, 240, 240) : cv::Scalar(15, 15, 15);
  const int thickness = 6;
  int base = 0;
  const double scale = cv::getFontScaleFromHeight(cv::FONT_HERSHEY_SIMPLEX, 38, thickness);
  const cv::Size ts = cv::getTextSize(o.label, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base);
  cv::putText(patch, o.label, cv::Point((kPatch - ts.width) / 2, (kPatch + ts.height) / 2),
              cv::FONT_HERSHEY_SIMPLEX, scale, ink, thickness, cv::LINE_AA);
  // Patch corners (top-left, top-right, bottom-right, bottom-left) <- top face corners
  // (+x+y, +x-y, -x-y, -x+y) in the object's frame: the digit's up is the object's +x.
  std::vector<cv::Point2f> dst;
  for (const auto& p : top) {
    const Eigen::Vector2d q = cam.project(p);
    dst.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }
  const cv::Rect roi = cv::boundingRect(dst) & cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (roi.width < 2 || roi.height < 2) return;
  for (auto& p : dst) p -= cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
  const std::vector<cv::Point2f> src = {{0, 0}, {kPatch, 0}, {kPatch, kPatch}, {0, kPatch}};
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat warped, weight;
  cv::warpPerspective(patch, warped, H, roi.size(), cv::INTER_AREA, cv::BORDER_CONSTANT);
  cv::warpPerspective(cv::Mat(kPatch, kPatch, CV_8UC1, cv::Scalar(255)), weight, H, roi.size(),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::Mat region = rgb(roi);
  for (int y = 0; y < roi.height; ++y) {
    auto* out = region.ptr<cv::Vec3b>(y);
    const auto* in = warped.ptr<cv::Vec3b>(y);
    const auto* w = weight.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      if (w[x] == 0) continue;
      const int a = w[x];
      for (int c = 0; c < 3; ++c)
        out[x][c] = static_cast<std::uint8_t>((in[x][c] * a + out[x][c] * (255 - a) + 127) / 255);
    }
  }
}

void draw_box(Canvas& cv, const SceneObject& o, const Eigen::Vector3d& colour, const Light& light) {
  const Eigen::Vector3d h = 0.5 * o.size;
  auto corner = [&](double sx, double sy, double sz) {
    return Eigen::Vector3d(o.position +
                           rotate_yaw(Eigen::Vector3d(sx * h.x(), sy * h.y(), sz * h.z()), o.yaw));
  };
  struct F {
    Eigen::Vector3d n;
    std::vector<Eigen::Vector3d> p;
  };
  const std::vector<F> faces = {
      {rotate_yaw({1, 0, 0}, o.yaw),
       {corner(1, 1, 1), corner(1, -1, 1), corner(1, -1, -1), corner(1, 1, -1)}},
      {rotate_yaw({-1, 0, 0}, o.yaw),
       {corner(-1, 1, 1), corner(-1, -1, 1), corner(-1, -1, -1), corner(-1, 1, -1)}},
      {rotate_yaw({0, 1, 0}, o.yaw),
       {corner(1, 1, 1), corner(-1, 1, 1), corner(-1, 1, -1), corner(1, 1, -1)}},
      {rotate_yaw({0, -1, 0}, o.yaw),
       {corner(1, -1, 1), corner(-1, -1, 1), corner(-1, -1, -1), corner(1, -1, -1)}},
  };
  for (const auto& f : faces) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : f.p) centre += 0.25 * p;
    if (cv.facing(f.n, centre)) cv.face(f.p, to_scalar(colour, light.shade(f.n)), o.id, true);
  }
  const std::vector<Eigen::Vector3d> top = {corner(1, 1, 1), corner(1, -1, 1), corner(-1, -1, 1),
                                            corner(-1, 1, 1)};
  const cv::Scalar top_colour = to_scalar(colour, light.shade(Eigen::Vector3d::UnitZ()));
  cv.face(top, top_colour, o.id, false);
  if (!o.label.empty()) draw_label(cv.rgb_, cv.cam_, o, top_colour, top);
  cv::polylines(cv.rgb_, cv.project(top), true, top_colour * 0.7, 1, cv::LINE_AA, kShift);
}

void draw_cylinder(Canvas& cv, const SceneObject& o, const Eigen::Vector3d& colour,
                   const Light& light) {
  const double r = 0.5 * o.size.x(), hz = 0.5 * o.size.z();
  std::vector<Eigen::Vector3d> top, bottom;
  for (int i = 0; i < kCylinderSides; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kCylinderSides;
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0.0);
    top.push_back(o.position + r * d + Eigen::Vector3d(0, 0, hz));
    bottom.push_back(o.position + r * d - Eigen::Vector3d(0, 0, hz));
  }
  for (int i = 0; i < kCylinderSides; ++i) {
    const int j = (i + 1) % kCylinderSides;
    const double a = 2.0 * std::numbers::pi * (i + 0.5) / kCylinderSides;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    const Eigen::Vector3d centre = 0.25 * (top[i] + top[j] + bottom[i] + bottom[j]);
    if (!cv.facing(n, centre)) continue;
    cv.face({top[i], top[j], bottom[j], bottom[i]}, to_scalar(colour, light.shade(n)), o.id, false);
  }
  const cv::Scalar tc = to_scalar(colour, light.shade(Eigen::Vector3d::UnitZ()));
  cv.face(top, tc, o.id, false);
  // A rim one shade darker, as the lid of a can.
  cv::polylines(cv.rgb_, cv.project(top), true, tc * 0.75, 1, cv::LINE_AA, kShift);
}

// Spheres are ray-cast per pixel (exact silhouette and smooth shading).
void draw_sphere(Canvas& cv, const SceneObject& o, const Eigen::Vector3d& colour,
                 const Light& light) {
  const Camera& cam = cv.cam_;
  const double r = 0.5 * o.size.x();
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p =
        o.position + r * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    const Eigen::Vector2d q = cam.project(p);
    u0 = std::min(u0, q.x());
    v0 = std::min(v0, q.y());
    u1 = std::max(u1, q.x());
    v1 = std::max(v1, q.y());
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(u0))),
            y0 = std::max(0, static_cast<int>(std::floor(v0)));
  const int x1 = std::min(cv.rgb_.cols - 1, static_cast<int>(std::ceil(u1)));
  const int y1 = std::min(cv.rgb_.rows - 1, static_cast<int>(std::ceil(v1)));
  const Eigen::Vector3d oc = cam.position - o.position;
  for (int y = y0; y <= y1; ++y) {
    auto* out = cv.rgb_.ptr<cv::Vec3b>(y);
    auto* id = cv.ids_.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector3d d =
          (cam.rotation * Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0))
              .normalized();
      const double b = oc.dot(d);
      const double disc = b * b - (oc.squaredNorm() - r * r);
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      const Eigen::Vector3d n = (oc + t * d) / r;
      const cv::Scalar c = to_scalar(
          colour,
          light.shade(n) +
              0.25 * std::pow(std::max(0.0, n.dot((light.direction - d).normalized())), 20));
      out[x] = cv::Vec3b(static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
                         static_cast<std::uint8_t>(c[2]));
      id[x] = static_cast<std::uint8_t>(o.id + 1);
    }
  }
}

// Outline points of an object (footprint at the bottom and the top) for its cast shadow.
std::vector<Eigen::Vector3d> outline(const SceneObject& o) {
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d h = 0.5 * o.size;
  if (o.shape == Shape::kBox) {
    for (int k = 0; k < 8; ++k) {
      pts.push_back(o.position +
                    rotate_yaw(Eigen::Vector3d(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(),
                                               k & 4 ? h.z() : -h.z()),
                               o.yaw));
    }
  } else {
    for (int i = 0; i < 16; ++i) {
      const double a = 2.0 * std::numbers::pi * i / 16;
      const Eigen::Vector3d d(h.x() * std::cos(a), h.x() * std::sin(a), 0.0);
      if (o.shape == Shape::kCylinder) {
        pts.push_back(o.position + d + Eigen::Vector3d(0, 0, h.z()));
        pts.push_back(o.position + d - Eigen::Vector3d(0, 0, h.z()));
      } else {
        pts.push_back(o.position + d);
        pts.push_back(o.position + 0.5 * d + Eigen::Vector3d(0, 0, 0.87 * h.z()));
      }
    }
  }
  return pts;
}

// Soft cast shadows of the objects on the table: their outlines projected along the light,
// filled, blurred and applied (darkening) only inside their common bounding box.
void draw_shadows(cv::Mat& rgb, const Camera& cs, const common::Scene& scene, const Light& light,
                  int supersample) {
  const double table_z = scene.table.z;
  std::vector<std::vector<cv::Point>> hulls;
  cv::Rect box;
  for (const auto& o : scene.objects) {
    std::vector<cv::Point> px;
    for (const auto& p : outline(o)) {
      const double lift = (p.z() - table_z) / light.direction.z();
      px.push_back(to_fixed(cs.project(p - lift * light.direction)));
    }
    std::vector<cv::Point> hull;
    cv::convexHull(px, hull);
    const cv::Rect r = cv::boundingRect(hull);
    const cv::Rect pr(r.x >> kShift, r.y >> kShift, (r.width >> kShift) + 2,
                      (r.height >> kShift) + 2);
    box = hulls.empty() ? pr : (box | pr);
    hulls.push_back(std::move(hull));
  }
  const int pad = 4 * supersample;
  box = cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) &
        cv::Rect(0, 0, cs.width, cs.height);
  if (hulls.empty() || box.area() <= 0) return;
  cv::Mat shadow(box.size(), CV_8UC1, cv::Scalar(0));
  const cv::Point offset(-box.x * static_cast<int>(kOne), -box.y * static_cast<int>(kOne));
  for (auto& hull : hulls) {
    for (auto& p : hull) p += offset;
    cv::fillConvexPoly(shadow, hull, cv::Scalar(255), cv::LINE_AA, kShift);
  }
  cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), 1.2 * supersample);
  cv::Mat region = rgb(box);
  for (int y = 0; y < region.rows; ++y) {
    auto* p = region.ptr<cv::Vec3b>(y);
    const auto* sh = shadow.ptr<std::uint8_t>(y);
    for (int x = 0; x < region.cols; ++x) {
      if (sh[x] == 0) continue;
      const int k = 255 * 255 - 100 * sh[x];
      for (int c = 0; c < 3; ++c) p[x][c] = static_cast<std::uint8_t>(p[x][c] * k / (255 * 255));
    }
  }
}

// The objects far to near (by the depth of each one's centre along the optical axis), each
// colour jittered by a draw from `rng`.
void draw_objects(Canvas& canvas, const common::Scene& scene, const Light& light,
                  double colour_jitter, Random& rng) {
  std::vector<const SceneObject*> order;
  for (const auto& o : scene.objects) order.push_back(&o);
  std::stable_sort(order.begin(), order.end(), [&](const SceneObject* a, const SceneObject* b) {
    return canvas.cam_.to_camera(a->position).z() > canvas.cam_.to_camera(b->position).z();
  });
  std::vector<Eigen::Vector3d> jitter(scene.objects.size());
  for (auto& j : jitter) {
    j = Eigen::Vector3d::Constant(1.0) +
        colour_jitter * Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  for (const SceneObject* o : order) {
    const Eigen::Vector3d colour = o->colour.cwiseProduct(jitter[o->id % jitter.size()]);
    switch (o->shape) {
      case Shape::kBox:
        draw_box(canvas, *o, colour, light);
        break;
      case Shape::kCylinder:
        draw_cylinder(canvas, *o, colour, light);
        break;
      case Shape::kSphere:
        draw_sphere(canvas, *o, colour, light);
        break;
    }
  }
}

// Sensor noise: OpenCV's RNG (multiply-with-carry, Ziggurat normals) seeded from ours, fast and
// fixed.
void add_noise(cv::Mat& rgb, double sd, std::uint64_t seed) {
  cv::Mat f, n(rgb.size(), CV_32FC3);
  cv::RNG cvrng(seed);
  cvrng.fill(n, cv::RNG::NORMAL, 0.0, sd);
  rgb.convertTo(f, CV_32FC3);
  f += n;
  f.convertTo(rgb, CV_8UC3);
}

// The target's visible silhouette at the image's size (from the supersampled id buffer) and its
// tight box; a target hidden or below a pixel gets the box of its centre's projection.
void target_ground_truth(Rendered& out, const cv::Mat& ids, const Camera& cam,
                         const SceneObject& target) {
  cv::Mat m = (ids == target.id + 1);  // 255 where the target is visible
  cv::Mat small;
  cv::resize(m, small, out.mask.size(), 0, 0, cv::INTER_AREA);
  out.mask = small >= 128;
  out.mask /= 255;
  cv::Mat nz;
  cv::findNonZero(out.mask, nz);
  if (!nz.empty()) {
    const cv::Rect r = cv::boundingRect(nz);
    out.bbox = Eigen::Vector4d(r.x, r.y, r.x + r.width - 1, r.y + r.height - 1);
  } else {
    const Eigen::Vector2d c = cam.project(target.position);
    out.bbox =
        Eigen::Vector4d(std::round(c.x()), std::round(c.y()), std::round(c.x()), std::round(c.y()));
  }
  out.image.target_mask = out.mask;
  out.image.target_box = out.bbox;
}

}  // namespace

Rendered render_scene(const common::Scene& scene, int target_class, const RenderConfig& cfg,
                      std::uint64_t seed) {
  if (cfg.supersample < 1 || cfg.supersample > 4) {
    throw Error("render: supersample " + std::to_string(cfg.supersample) +
                " is out of range; expected 1..4");
  }
  const SceneObject* target = nullptr;
  if (target_class >= 0) {
    target = scene.find_class(target_class);
    if (target == nullptr) {
      throw Error("render: the target class " + std::to_string(target_class) +
                  " is not in the scene (" + std::to_string(scene.objects.size()) + " objects)");
    }
  }
  if (scene.objects.size() > 250) throw Error("render: more than 250 objects in a scene");
  Random rng(seed);
  const Camera& cam = scene.camera;
  const Camera cs = cam.scaled(cfg.supersample);

  Light light;
  light.brightness = 1.0 + cfg.light_jitter * rng.uniform(-1.0, 1.0);
  light.ambient = 0.45 + 0.5 * cfg.light_jitter * rng.uniform(-1.0, 1.0);
  light.direction = Eigen::Vector3d(-0.35 + cfg.light_jitter * rng.normal(),
                                    0.45 + cfg.light_jitter * rng.normal(), 1.0)
                        .normalized();

  // Per-thread canvases, reused between calls: fresh large buffers cost more in page faults
  // than the drawing itself.
  thread_local cv::Mat rgb_buffer, ids_buffer;
  rgb_buffer.create(cs.height, cs.width, CV_8UC3);
  ids_buffer.create(cs.height, cs.width, CV_8UC1);
  cv::Mat& rgb = rgb_buffer;
  cv::Mat& ids = ids_buffer;
  ids.setTo(cv::Scalar(0));
  rgb.setTo(to_scalar(Eigen::Vector3d(0.42, 0.40, 0.37), light.brightness));
  Canvas canvas(cs, rgb, ids);

  const common::TableTop& t = scene.table;
  const Eigen::Vector2d h = 0.5 * t.size;
  const std::vector<Eigen::Vector3d> table = {{t.centre.x() + h.x(), t.centre.y() + h.y(), t.z},
                                              {t.centre.x() + h.x(), t.centre.y() - h.y(), t.z},
                                              {t.centre.x() - h.x(), t.centre.y() - h.y(), t.z},
                                              {t.centre.x() - h.x(), t.centre.y() + h.y(), t.z}};
  const cv::Scalar table_colour = to_scalar(t.colour, light.shade(Eigen::Vector3d::UnitZ()));
  cv::fillConvexPoly(rgb, canvas.project(table), table_colour, cv::LINE_AA, kShift);
  if (cfg.shadows) draw_shadows(rgb, cs, scene, light, cfg.supersample);
  draw_objects(canvas, scene, light, cfg.colour_jitter, rng);

  Rendered out;
  out.image.camera = cam;
  cv::resize(rgb, out.image.rgb, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  if (cfg.noise > 0.0) add_noise(out.image.rgb, cfg.noise, rng.bits());
  out.mask = cv::Mat::zeros(cam.height, cam.width, CV_8UC1);
  if (target != nullptr) target_ground_truth(out, ids, cam, *target);
  return out;
}

void draw_trajectory(cv::Mat& rgb, const Camera& camera, const Eigen::MatrixXd& positions,
                     const cv::Scalar& colour, int thickness) {
  if (positions.rows() == 0) return;
  const double s = static_cast<double>(rgb.cols) / camera.width;
  const Camera c = camera.scaled(s);
  std::vector<cv::Point> pts;
  for (Eigen::Index i = 0; i < positions.rows(); ++i) {
    pts.push_back(to_fixed(c.project(positions.row(i).transpose())));
  }
  cv::polylines(rgb, pts, false, colour, thickness, cv::LINE_AA, kShift);
  cv::circle(rgb, pts.front(), static_cast<int>(2 * thickness * kOne), colour, cv::FILLED,
             cv::LINE_AA, kShift);
  cv::circle(rgb, pts.back(), static_cast<int>(3 * thickness * kOne), colour, thickness,
             cv::LINE_AA, kShift);
}

}  // namespace cmpflow::scene
