// SPDX-License-Identifier: MIT
// Rig files (yaml-cpp), common rectification of 2..6 cameras and the rig mapping.
#include "sm/sw/rig.hpp"
#include "sm/sw/text.hpp"
#include "sm/sw/yaml_keys.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <yaml-cpp/yaml.h>

namespace sm::rig {

namespace {

using text::num;

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

struct Ctx {
  std::string file;
  std::string camera;  // empty at top level
  std::string where(const std::string& field) const {
    return file + ": " + (camera.empty() ? "" : "camera '" + camera + "' ") + field;
  }
};

YAML::Node need(const YAML::Node& n, const char* key, const Ctx& ctx) {
  const YAML::Node v = n[key];
  if (!v || v.IsNull()) throw std::invalid_argument(ctx.where(key) + " is missing");
  return v;
}

double as_double(const YAML::Node& n, const std::string& field, const Ctx& ctx) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument(ctx.where(field) + " = '" + (n.IsScalar() ? n.Scalar() : "?") +
                                "' is not a finite number");
  }
}

int as_int(const YAML::Node& n, const std::string& field, const Ctx& ctx) {
  try {
    return n.as<int>();
  } catch (const std::exception&) {
    throw std::invalid_argument(ctx.where(field) + " = '" + (n.IsScalar() ? n.Scalar() : "?") +
                                "' is not an integer");
  }
}

std::vector<double> numbers(const YAML::Node& n, const std::string& field, std::size_t count,
                            const Ctx& ctx) {
  std::vector<double> out;
  if (!n.IsSequence()) throw std::invalid_argument(ctx.where(field) + " is not a list");
  for (const auto& item : n) {
    if (item.IsSequence()) {
      for (const auto& v : item) out.push_back(as_double(v, field, ctx));
    } else {
      out.push_back(as_double(item, field, ctx));
    }
  }
  if (out.size() != count) {
    throw std::invalid_argument(ctx.where(field) + " has " + std::to_string(out.size()) +
                                " numbers, expected " + std::to_string(count));
  }
  return out;
}

void check_keys(const YAML::Node& n, std::initializer_list<const char*> allowed,
                const std::string& prefix, const Ctx& ctx) {
  yaml::check_keys(n, allowed, ctx.where(prefix));
}

/// A non-empty scalar text (names, file names).
std::string as_text(const YAML::Node& n, const std::string& field, const Ctx& ctx) {
  if (!n.IsScalar() || n.Scalar().empty()) {
    throw std::invalid_argument(ctx.where(field) + " = '" + (n.IsScalar() ? n.Scalar() : "") +
                                "' is not a non-empty text");
  }
  return n.Scalar();
}

Matrix3d matrix(const YAML::Node& n, const char* field, const Ctx& ctx) {
  const auto v = numbers(need(n, field, ctx), field, 9, ctx);
  Matrix3d m;
  m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return m;
}

void emit_matrix(YAML::Emitter& out, const Matrix3d& m) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) {
    out << YAML::Flow << YAML::BeginSeq << m(r, 0) << m(r, 1) << m(r, 2) << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

Camera load_camera(const YAML::Node& item, Ctx& cc) {
  Camera cam;
  cam.name = as_text(need(item, "name", cc), "name", cc);
  cc.camera = cam.name;
  check_keys(item, {"name", "width", "height", "K", "distortion", "R", "t", "images", "image"}, "",
             cc);
  cam.width = as_int(need(item, "width", cc), "width", cc);
  cam.height = as_int(need(item, "height", cc), "height", cc);
  cam.K = matrix(item, "K", cc);
  const auto dist = numbers(need(item, "distortion", cc), "distortion", 5, cc);
  std::copy(dist.begin(), dist.end(), cam.distortion.begin());
  cam.R = matrix(item, "R", cc);
  const auto t = numbers(need(item, "t", cc), "t", 3, cc);
  cam.t = Vector3d(t[0], t[1], t[2]);
  if (const YAML::Node im = item["images"]; im) {
    if (!im.IsSequence()) throw std::invalid_argument(cc.where("images") + " is not a list");
    for (const auto& f : im) cam.images.push_back(as_text(f, "images", cc));
  }
  if (const YAML::Node one = item["image"]; one) cam.images.push_back(as_text(one, "image", cc));
  return cam;
}

}  // namespace

Eigen::Vector3d Camera::centre() const { return -R.transpose() * t; }

Eigen::Vector2d Camera::project(const Eigen::Vector3d& xc) const {
  if (!(xc.z() > 0)) {
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  }
  const double x = xc.x() / xc.z(), y = xc.y() / xc.z();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {K(0, 0) * xd + K(0, 2), K(1, 1) * yd + K(1, 2)};
}

void Rig::validate() const {
  const int n = static_cast<int>(cameras.size());
  if (n < 2 || n > 6) {
    throw std::invalid_argument("rig '" + name + "': cameras = " + std::to_string(n) +
                                " is out of range [2, 6]");
  }
  for (int c = 0; c < n; ++c) {
    const Camera& cam = cameras[static_cast<std::size_t>(c)];
    const std::string who = "camera " + std::to_string(c) + " '" + cam.name + "' ";
    if (cam.name.empty()) throw std::invalid_argument(who + "name is empty");
    for (int o = 0; o < c; ++o) {
      if (cameras[static_cast<std::size_t>(o)].name == cam.name) {
        throw std::invalid_argument(who + "name is used twice");
      }
    }
    if (cam.width < 1 || cam.width > 2048 || cam.height < 1 || cam.height > 2048) {
      throw std::invalid_argument(who + "size " + std::to_string(cam.width) + "x" +
                                  std::to_string(cam.height) + " is out of range [1, 2048]");
    }
    if (cam.width != cameras[0].width || cam.height != cameras[0].height) {
      throw std::invalid_argument(who + "size " + std::to_string(cam.width) + "x" +
                                  std::to_string(cam.height) + " differs from the base camera's " +
                                  std::to_string(cameras[0].width) + "x" +
                                  std::to_string(cameras[0].height));
    }
    const Matrix3d& k = cam.K;
    if (!(k(0, 0) > 0) || !(k(1, 1) > 0) || k(0, 1) != 0 || k(1, 0) != 0 || k(2, 0) != 0 ||
        k(2, 1) != 0 || k(2, 2) != 1) {
      throw std::invalid_argument(
          who + "K must be [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0 (got fx = " + num(k(0, 0)) +
          ", fy = " + num(k(1, 1)) + ", skew = " + num(k(0, 1)) + ")");
    }
    const double orth = (cam.R * cam.R.transpose() - Matrix3d::Identity()).norm();
    if (!(orth < 1e-6) || !(std::abs(cam.R.determinant() - 1) < 1e-6)) {
      throw std::invalid_argument(who + "R is not a rotation (|R R^T - I| = " + num(orth) +
                                  ", det = " + num(cam.R.determinant()) + ")");
    }
    for (double d : cam.distortion) {
      if (!std::isfinite(d)) throw std::invalid_argument(who + "distortion is not finite");
    }
    if (!cam.t.allFinite()) throw std::invalid_argument(who + "t is not finite");
  }
  const Vector3d c0 = cameras[0].centre();
  for (int c = 1; c < n; ++c) {
    const Camera& cam = cameras[static_cast<std::size_t>(c)];
    const double b = (cam.centre() - c0).norm();
    const double scale = std::max({1.0, c0.norm(), cam.centre().norm()});
    if (!(b >= kMinRelativeBaseline * scale)) {
      throw std::invalid_argument(
          "camera " + std::to_string(c) + " '" + cam.name + "' baseline |C - C_base| = " + num(b) +
          " is below " + num(kMinRelativeBaseline * scale) +
          " (1e-6 x max(1 unit of t, the "
          "centres' distance from the origin)): the cameras coincide (the same images for both?)");
    }
  }
  const auto check_view = [](const std::optional<double>& v, const char* field, double lo,
                             double hi) {
    if (v && !(std::isfinite(*v) && *v >= lo && *v <= hi)) {
      throw std::invalid_argument(std::string("rectified.") + field + " = " + num(*v) +
                                  " is out of range [" + num(lo) + ", " + num(hi) + "]");
    }
  };
  check_view(rectified.focal_px, "focal_px", 1, 100000);
  check_view(rectified.cx, "cx", 0, cameras[0].width - 1);
  check_view(rectified.cy, "cy", 0, cameras[0].height - 1);
}

Rig Rig::select(const std::vector<std::string>& names) const {
  if (names.empty()) return *this;
  Rig out = *this;
  out.cameras.clear();
  for (const auto& want : names) {
    bool found = false;
    for (const Camera& cam : cameras) {
      if (cam.name == want) {
        out.cameras.push_back(cam);
        found = true;
      }
    }
    if (!found) {
      std::string have;
      for (const Camera& cam : cameras) have += (have.empty() ? "" : ", ") + cam.name;
      throw std::invalid_argument("camera '" + want + "' is not in the rig '" + name +
                                  "' (it has: " + have + ")");
    }
  }
  out.validate();
  return out;
}

Rig load(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument("rig file '" + path + "' cannot be read");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("rig file '" + path + "' is not valid YAML: " + e.what());
  }
  Ctx ctx{path, ""};
  if (!root.IsMap()) throw std::invalid_argument(path + ": not a YAML map with a 'cameras' list");
  check_keys(root, {"name", "rectified", "cameras"}, "", ctx);
  Rig rig;
  if (root["name"]) rig.name = as_text(root["name"], "name", ctx);
  if (const YAML::Node r = root["rectified"]; r) {
    if (!r.IsMap()) throw std::invalid_argument(ctx.where("rectified") + " is not a map");
    check_keys(r, {"focal_px", "cx", "cy"}, "rectified.", ctx);
    if (r["focal_px"]) rig.rectified.focal_px = as_double(r["focal_px"], "rectified.focal_px", ctx);
    if (r["cx"]) rig.rectified.cx = as_double(r["cx"], "rectified.cx", ctx);
    if (r["cy"]) rig.rectified.cy = as_double(r["cy"], "rectified.cy", ctx);
  }
  const YAML::Node cams = need(root, "cameras", ctx);
  if (!cams.IsSequence()) throw std::invalid_argument(ctx.where("cameras") + " is not a list");
  int index = 0;
  for (const auto& item : cams) {
    Ctx cc{path, "#" + std::to_string(index)};
    if (!item || item.IsNull() || !item.IsMap()) {
      throw std::invalid_argument(path + ": camera #" + std::to_string(index) +
                                  " is missing (empty list item)");
    }
    rig.cameras.push_back(load_camera(item, cc));
    ++index;
  }
  try {
    rig.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  return rig;
}

std::string to_yaml(const Rig& rig, const std::string& comment) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << rig.name;
  const RectifiedView& rv = rig.rectified;
  if (rv.focal_px || rv.cx || rv.cy) {
    out << YAML::Key << "rectified" << YAML::Value << YAML::BeginMap;
    if (rv.focal_px) out << YAML::Key << "focal_px" << YAML::Value << *rv.focal_px;
    if (rv.cx) out << YAML::Key << "cx" << YAML::Value << *rv.cx;
    if (rv.cy) out << YAML::Key << "cy" << YAML::Value << *rv.cy;
    out << YAML::EndMap;
  }
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const Camera& cam : rig.cameras) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << cam.name;
    out << YAML::Key << "width" << YAML::Value << cam.width;
    out << YAML::Key << "height" << YAML::Value << cam.height;
    out << YAML::Key << "K" << YAML::Value;
    emit_matrix(out, cam.K);
    out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double d : cam.distortion) out << d;
    out << YAML::EndSeq;
    out << YAML::Key << "R" << YAML::Value;
    emit_matrix(out, cam.R);
    out << YAML::Key << "t" << YAML::Value << YAML::Flow << YAML::BeginSeq << cam.t.x() << cam.t.y()
        << cam.t.z() << YAML::EndSeq;
    if (!cam.images.empty()) {
      out << YAML::Key << "images" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const auto& f : cam.images) out << f;
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::string head;
  std::istringstream is(comment);
  for (std::string line; std::getline(is, line);) head += "# " + line + "\n";
  return head + out.c_str() + "\n";
}

Eigen::Matrix3d Rectification::camera_rotation(const Rig& rig, int c) const {
  return R * rig.cameras[static_cast<std::size_t>(c)].R.transpose();
}

std::string x_axis_warning(const Rig& rig, const Rectification& r) {
  if (!r.ambiguous_x) return "";
  char angle[32];
  std::snprintf(angle, sizeof angle, "%.1f", r.x_angle_deg);
  return "camera 1 '" + rig.cameras[1].name + "' baseline runs at " + angle +
         " degrees to the base camera's rows, within 5 degrees of the diagonal: the rectified x "
         "axis follows the base's " +
         (r.x_angle_deg <= 45.0 ? "+x" : "+y") +
         " axis, and a rotation of a few degrees would switch it";
}

Rectification rectify(const Rig& rig) {
  rig.validate();
  const Camera& base = rig.cameras[0];
  const Vector3d c0 = base.centre();
  const Vector3d b1 = rig.cameras[1].centre() - c0;
  Rectification r;
  r.unit_baseline = b1.norm();
  Vector3d x = b1 / r.unit_baseline;
  // Sign: along the base camera's axis (+x, else +y) closest to the baseline, so that a small roll
  // never flips it; near the diagonal the choice is ambiguous (a warning, docs/lut.md).
  const double ax = x.dot(base.R.row(0).transpose()), ay = x.dot(base.R.row(1).transpose());
  const double axis = std::abs(ax) >= std::abs(ay) ? ax : ay;
  if (axis < 0) x = -x;
  r.x_angle_deg = std::atan2(std::abs(ay), std::abs(ax)) * 180.0 / M_PI;  // 0: along rows
  r.ambiguous_x = std::abs(r.x_angle_deg - 45.0) < 5.0;
  Vector3d z0 = Vector3d::Zero();
  for (const Camera& cam : rig.cameras) z0 += cam.R.row(2).transpose();
  z0.normalize();
  // Plane of the centres, if they clearly span one (off-line spread above 10 % of the extent);
  // a line rig with small machining offsets keeps the mean optical axis instead.
  Matrix3d scatter = Matrix3d::Zero();
  for (std::size_t c = 1; c < rig.cameras.size(); ++c) {
    const Vector3d d = rig.cameras[c].centre() - c0;
    scatter += d * d.transpose();
  }
  Vector3d z;
  bool planar = false;
  if (rig.cameras.size() >= 3) {
    const Eigen::SelfAdjointEigenSolver<Matrix3d> es(scatter);  // ascending eigenvalues
    if (es.eigenvalues()(1) > 1e-2 * es.eigenvalues()(2)) {
      z = es.eigenvectors().col(0);
      if (z.dot(z0) < 0) z = -z;
      x = (x - x.dot(z) * z).normalized();
      planar = true;
    }
  }
  if (!planar) z = (z0 - z0.dot(x) * x).normalized();
  const Vector3d y = z.cross(x);
  r.R.row(0) = x.transpose();
  r.R.row(1) = y.transpose();
  r.R.row(2) = z.transpose();
  r.width = base.width;
  r.height = base.height;
  const RectifiedView& rv = rig.rectified;
  const double f = rv.focal_px.value_or(0.5 * (base.K(0, 0) + base.K(1, 1)));
  r.K << f, 0, rv.cx.value_or((base.width - 1) / 2.0), 0, f,
      rv.cy.value_or((base.height - 1) / 2.0), 0, 0, 1;
  for (const Camera& cam : rig.cameras) {
    r.baseline.push_back(r.R * (cam.centre() - c0) / r.unit_baseline);
  }
  return r;
}

RigMapping::RigMapping(Rig rig, int disparities, int min_disparity)
    : rig_(std::move(rig)),
      rect_(rectify(rig_)),
      disparities_(disparities),
      min_disparity_(min_disparity) {
  if (disparities < 1 || disparities > 256) {
    throw std::invalid_argument("disparities = " + std::to_string(disparities) +
                                " is out of range [1, 256]");
  }
  if (min_disparity < 0 || min_disparity > 1024) {
    throw std::invalid_argument("min_disparity = " + std::to_string(min_disparity) +
                                " is out of range [0, 1024]");
  }
  const Vector3d c0 = rig_.cameras[0].centre();
  const double fb = rect_.K(0, 0) * rect_.unit_baseline;
  for (const Camera& cam : rig_.cameras) {
    m_.push_back(cam.R * rect_.R.transpose() * rect_.K.inverse());
    v_.push_back((cam.R * c0 + cam.t) / fb);
  }
  for (int c = 0; c < num_cameras(); ++c) check_distortion(c);
}

double RigMapping::used_radius(int camera) const {
  const auto c = static_cast<std::size_t>(camera);
  const Camera& cam = rig_.cameras[c];
  const int step = 4;
  double r_max = 0.0;
  const int last = camera == 0 ? 0 : disparities_ - 1;
  for (int k : {0, last / 2, last}) {
    const double d = camera == 0 ? 0.0 : min_disparity_ + k;
    for (int y = 0; y < height() + step - 1; y += step) {
      for (int x = 0; x < width() + step - 1; x += step) {
        const double xs = std::min(x, width() - 1), ys = std::min(y, height() - 1);
        const Vector3d xc = m_[c] * Vector3d(xs, ys, 1.0) + d * v_[c];
        if (!(xc.z() > 0)) continue;  // behind the camera: counted with the table
        const Vector2d p = cam.project(xc);
        if (p.x() < 0 || p.x() > cam.width - 1 || p.y() < 0 || p.y() > cam.height - 1) continue;
        r_max = std::max(r_max, std::hypot(xc.x() / xc.z(), xc.y() / xc.z()));
      }
    }
  }
  return r_max;
}

void RigMapping::check_distortion(int camera) const {
  const Camera& cam = rig_.cameras[static_cast<std::size_t>(camera)];
  const double k1 = cam.distortion[0], k2 = cam.distortion[1], k3 = cam.distortion[4];
  const double r_max = used_radius(camera);
  const int steps = 1024;
  for (int i = 1; i <= steps; ++i) {
    const double r = r_max * i / steps, r2 = r * r;
    // d/dr of r (1 + k1 r^2 + k2 r^4 + k3 r^6)
    if (!(1 + r2 * (3 * k1 + r2 * (5 * k2 + r2 * 7 * k3)) > 0)) {
      throw std::invalid_argument("camera '" + cam.name + "' distortion (k1 = " + num(k1) +
                                  ", k2 = " + num(k2) + ", k3 = " + num(k3) +
                                  ") folds over inside the used image area: the radius r (1 + k1 "
                                  "r^2 + k2 r^4 + k3 r^6) stops growing at r = " +
                                  num(std::round(r * 1e4) / 1e4) +
                                  " (normalised) but table points inside the image reach r = " +
                                  num(std::round(r_max * 1e4) / 1e4));
    }
  }
}

Eigen::Vector2d RigMapping::position(int camera, int plane, double x, double y) const {
  const auto c = static_cast<std::size_t>(camera);
  const double d = camera == 0 ? 0.0 : min_disparity_ + plane;
  return rig_.cameras[c].project(m_[c] * Vector3d(x, y, 1.0) + d * v_[c]);
}

}  // namespace sm::rig
