#include "sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "core/check.h"
#include "core/look.h"
#include "core/rng.h"
#include "sim/noise.h"

namespace kinsim::sim {
namespace {

namespace fs = std::filesystem;

/// A short, one-line rendering of a YAML value for error messages.
std::string Show(const YAML::Node& node) {
  std::string s;
  if (!node.IsDefined() || node.IsNull()) {
    s = "null";
  } else if (node.IsScalar()) {
    s = "'" + node.Scalar() + "'";
  } else {
    YAML::Emitter out;
    out.SetMapFormat(YAML::Flow);
    out.SetSeqFormat(YAML::Flow);
    out << node;
    s = out.c_str();
  }
  for (char& c : s)
    if (c == '\n' || c == '\r' || static_cast<unsigned char>(c) < 0x20) c = ' ';
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

/// A YAML node with its key path, for errors that say where.
class Node {
 public:
  Node(YAML::Node node, std::string path, const std::string* file)
      : node_(std::move(node)), path_(std::move(path)), file_(file) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(*file_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " + what +
                     " (got " + Show(node_) + ")");
  }

  const std::string& path() const { return path_; }
  const YAML::Node& yaml() const { return node_; }
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }

  /// Requires a map whose keys are all in `allowed`, each once.
  void ExpectMap(const std::vector<std::string>& allowed) const {
    if (!node_.IsMap()) Fail("expected a map");
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Show(kv.first);
      Node child(kv.second, Join(key), file_);
      bool known = false;
      for (const auto& a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        child.FailKey("unknown key '" + key + "' (allowed: " + list + ")");
      }
      if (!seen.insert(key).second) child.FailKey("duplicate key '" + key + "'");
    }
  }

  bool Has(const char* key) const { return node_.IsMap() && node_[key].IsDefined(); }

  Node Get(const char* key) const {
    if (!Has(key)) Fail(std::string("missing required key '") + key + "'");
    return Child(key);
  }
  std::optional<Node> Find(const char* key) const {
    if (!Has(key)) return std::nullopt;
    return Child(key);
  }

  size_t SequenceSize() const {
    if (!node_.IsSequence()) Fail("expected a list");
    return node_.size();
  }
  Node At(size_t i) const { return Node(node_[i], path_ + "[" + std::to_string(i) + "]", file_); }

  std::string String() const {
    if (!node_.IsScalar()) Fail("expected a string");
    return node_.Scalar();
  }
  double Double() const {
    if (!node_.IsScalar()) Fail("expected a number");
    double v = 0;
    if (!YAML::convert<double>::decode(node_, v)) Fail("expected a number");
    if (!std::isfinite(v)) Fail("expected a finite number");
    return v;
  }
  double Positive() const {
    const double v = Double();
    if (!(v > 0)) Fail("expected a positive number");
    return v;
  }
  double InRange(double lo, double hi) const {
    const double v = Double();
    if (v < lo || v > hi) Fail("expected a number in [" + Num(lo) + ", " + Num(hi) + "]");
    return v;
  }
  int64_t Integer(int64_t lo, int64_t hi) const {
    const std::string what = "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    long long v = 0;
    if (!node_.IsScalar() || !YAML::convert<long long>::decode(node_, v) || v < lo || v > hi) Fail(what);
    return v;
  }
  uint64_t Unsigned() const {
    if (!node_.IsScalar()) Fail("expected a non-negative integer");
    unsigned long long v = 0;
    const std::string& s = node_.Scalar();
    if (s.empty() || s[0] == '-' || !YAML::convert<unsigned long long>::decode(node_, v))
      Fail("expected a non-negative integer");
    return v;
  }
  bool Bool() const {
    bool v = false;
    if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, v)) Fail("expected true or false");
    return v;
  }
  Eigen::VectorXd Vector(size_t n) const {
    if (!node_.IsSequence() || node_.size() != n) Fail("expected a list of " + std::to_string(n) + " numbers");
    Eigen::VectorXd v(n);
    for (size_t i = 0; i < n; ++i) v[i] = At(i).Double();
    return v;
  }
  Eigen::Vector3d Vec3() const { return Vector(3); }

 private:
  static std::string Num(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }
  std::string Join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  Node Child(const char* key) const { return Node(node_[key], Join(key), file_); }
  [[noreturn]] void FailKey(const std::string& what) const {
    throw InputError(*file_ + ": " + path_ + ": " + what);
  }

  YAML::Node node_;
  std::string path_;
  const std::string* file_;
};

// Names become directory names and JSON keys: keep them to a safe alphabet.
void CheckName(const Node& n, const std::string& name) {
  if (name.empty() || name.size() > 64) n.Fail("a name must have 1 to 64 characters");
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      n.Fail("a name may hold only letters, digits, '_', '-' and '.'");
  if (name == "." || name == ".." || name[0] == '.') n.Fail("a name may not start with '.'");
}

Eigen::Quaterniond FromRpyDeg(const Eigen::Vector3d& rpy_deg) {
  const Eigen::Vector3d r = rpy_deg * M_PI / 180.0;
  return Eigen::Quaterniond(Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()));
}

Eigen::Quaterniond ParseQuaternion(const Node& n) {
  const Eigen::VectorXd q = n.Vector(4);
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (quat.norm() < 1e-9) n.Fail("a quaternion [w, x, y, z] must not be zero");
  return quat.normalized();
}

Eigen::Quaterniond ParseRotation(const Node& n) {
  n.ExpectMap({"rpy_deg", "quaternion"});
  if (n.Has("rpy_deg") == n.Has("quaternion")) n.Fail("give exactly one of rpy_deg or quaternion");
  if (auto r = n.Find("rpy_deg")) return FromRpyDeg(r->Vec3());
  return ParseQuaternion(n.Get("quaternion"));
}

// OpenCV camera convention: z towards the target, x right, y down, with world z up.
Eigen::Matrix3d LookAt(const Node& n, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d f = to - from;
  if (f.norm() < 1e-9) n.Fail("look_at must differ from position");
  if (LooksVertically(f)) n.Fail("look_at straight up or down leaves the roll undefined; use rotation");
  return LookRotation(f);
}

Eigen::Isometry3d ParsePose(const Node& n) {
  n.ExpectMap({"position", "look_at", "rotation", "quaternion"});
  const int given = n.Has("look_at") + n.Has("rotation") + n.Has("quaternion");
  if (given > 1) n.Fail("give at most one of look_at, rotation or quaternion");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (auto p = n.Find("position")) pose.translation() = p->Vec3();
  if (auto l = n.Find("look_at")) pose.linear() = LookAt(*l, pose.translation(), l->Vec3());
  if (auto r = n.Find("rotation")) pose.linear() = ParseRotation(*r).toRotationMatrix();
  if (auto q = n.Find("quaternion")) pose.linear() = ParseQuaternion(*q).toRotationMatrix();
  return pose;
}

// Sensor parameters: one table, so documentation, defaults and parsing cannot drift apart.
struct ParamField {
  const char* key;
  std::function<void(const Node&, KinectParams*)> parse;
};

const std::vector<ParamField>& ParamFields() {
  static const std::vector<ParamField> fields = {
      {"width", [](const Node& n, KinectParams* p) { p->depth.width = n.Integer(1, 8192); }},
      {"height", [](const Node& n, KinectParams* p) { p->depth.height = n.Integer(1, 8192); }},
      {"fx", [](const Node& n, KinectParams* p) { p->depth.fx = n.Positive(); }},
      {"fy", [](const Node& n, KinectParams* p) { p->depth.fy = n.Positive(); }},
      {"cx", [](const Node& n, KinectParams* p) { p->depth.cx = n.Double(); }},
      {"cy", [](const Node& n, KinectParams* p) { p->depth.cy = n.Double(); }},
      // The colour camera at another resolution with the Kinect's horizontal field of view
      // (128 x 128: seed 002's head); rgb_fx, rgb_cx, ... after it still override.
      {"rgb_resolution", [](const Node& n, KinectParams* p) {
         if (!n.IsSequence() || n.SequenceSize() != 2) n.Fail("expected [width, height]");
         const int w = static_cast<int>(n.At(0).Integer(8, 8192)), h = static_cast<int>(n.At(1).Integer(8, 8192));
         const double f = KinectParams().rgb.fx * w / KinectParams().rgb.width;
         p->rgb = PinholeCamera{w, h, f, f, (w - 1) / 2.0, (h - 1) / 2.0};
       }},
      {"rgb_width", [](const Node& n, KinectParams* p) { p->rgb.width = n.Integer(1, 8192); }},
      {"rgb_height", [](const Node& n, KinectParams* p) { p->rgb.height = n.Integer(1, 8192); }},
      {"rgb_fx", [](const Node& n, KinectParams* p) { p->rgb.fx = n.Positive(); }},
      {"rgb_fy", [](const Node& n, KinectParams* p) { p->rgb.fy = n.Positive(); }},
      {"rgb_cx", [](const Node& n, KinectParams* p) { p->rgb.cx = n.Double(); }},
      {"rgb_cy", [](const Node& n, KinectParams* p) { p->rgb.cy = n.Double(); }},
      {"baseline", [](const Node& n, KinectParams* p) { p->baseline_m = n.InRange(1e-3, 1.0); }},
      {"rgb_offset", [](const Node& n, KinectParams* p) { p->rgb_offset_m = n.InRange(-1.0, 1.0); }},
      {"depth_min", [](const Node& n, KinectParams* p) { p->depth_min_m = n.InRange(0.05, 60.0); }},
      {"depth_max", [](const Node& n, KinectParams* p) { p->depth_max_m = n.InRange(0.05, 65.0); }},
      {"near_mode", [](const Node& n, KinectParams* p) { p->near_mode = n.Bool(); }},
      {"shadow", [](const Node& n, KinectParams* p) { p->shadow = n.Bool(); }},
      {"disparity_subpixel", [](const Node& n, KinectParams* p) { p->disparity_subpixel = static_cast<int>(n.Integer(1, 64)); }},
      {"ir_min", [](const Node& n, KinectParams* p) { p->ir_min = n.InRange(0, 100); }},
      {"theta_max_deg", [](const Node& n, KinectParams* p) { p->theta_max_deg = n.InRange(1, 90); }},
      {"lateral_sigma_px", [](const Node& n, KinectParams* p) { p->lateral_sigma_px = n.InRange(0, 10); }},
      {"lateral_theta_px", [](const Node& n, KinectParams* p) { p->lateral_theta_px = n.InRange(0, 10); }},
      {"axial_sigma0", [](const Node& n, KinectParams* p) { p->axial_sigma0_m = n.InRange(0, 1); }},
      {"axial_sigma2", [](const Node& n, KinectParams* p) { p->axial_sigma2_m = n.InRange(0, 1); }},
      {"axial_theta", [](const Node& n, KinectParams* p) { p->axial_theta_m = n.InRange(0, 1); }},
      {"noise_correlation_px", [](const Node& n, KinectParams* p) { p->noise_correlation_px = n.InRange(0, 20); }},
      {"window_px", [](const Node& n, KinectParams* p) { p->window_px = static_cast<int>(n.Integer(1, 31)); }},
      {"window_valid_fraction", [](const Node& n, KinectParams* p) { p->window_valid_fraction = n.InRange(0, 1); }},
      {"edge_fatten_px", [](const Node& n, KinectParams* p) { p->edge_fatten_px = static_cast<int>(n.Integer(0, 8)); }},
      {"bias", [](const Node& n, KinectParams* p) {
         const std::string v = n.String();
         if (v != "none" && v != "smooth" && v != "herrera") n.Fail("expected herrera, smooth or none");
         p->bias = v != "none";
         p->distortion = v == "herrera";
       }},
      {"bias_scale", [](const Node& n, KinectParams* p) { p->bias_scale = n.InRange(0, 0.2); }},
      {"distortion_scale", [](const Node& n, KinectParams* p) { p->distortion_scale = n.InRange(0, 10); }},
      {"distortion_decay", [](const Node& n, KinectParams* p) { p->distortion_decay = n.InRange(0, 0.05); }},
      {"device_seed", [](const Node& n, KinectParams* p) { p->device_seed = n.Unsigned(); }},
      {"interference_alpha", [](const Node& n, KinectParams* p) { p->interference_alpha = n.InRange(0, 100); }},
      {"interference_noise_px", [](const Node& n, KinectParams* p) { p->interference_noise_px = n.InRange(0, 10); }},
      {"rgb_noise_sigma", [](const Node& n, KinectParams* p) { p->rgb_noise_sigma = n.InRange(0, 1); }},
      {"rgb_max_gain", [](const Node& n, KinectParams* p) { p->rgb_max_gain = n.InRange(1, 16); }},
      {"rgb_supersample", [](const Node& n, KinectParams* p) {
         p->rgb_supersample = static_cast<int>(n.Integer(1, 5));
         if (p->rgb_supersample % 2 == 0) n.Fail("expected an odd number of samples per pixel (1, 3 or 5)");
       }},
      {"speckle_supersample", [](const Node& n, KinectParams* p) { p->speckle_supersample = static_cast<int>(n.Integer(1, 4)); }},
      {"speckle_reference", [](const Node& n, KinectParams* p) { p->speckle_reference_m = n.InRange(0.3, 10); }},
      {"speckle_search_px", [](const Node& n, KinectParams* p) { p->speckle_search_px = static_cast<int>(n.Integer(4, 256)); }},
      {"speckle_min_zncc", [](const Node& n, KinectParams* p) { p->speckle_min_zncc = n.InRange(0, 1); }},
      {"speckle_min_margin", [](const Node& n, KinectParams* p) { p->speckle_min_margin = n.InRange(0, 1); }},
      {"speckle_min_lit", [](const Node& n, KinectParams* p) { p->speckle_min_lit = n.InRange(0, 1); }},
      {"pattern_seed", [](const Node& n, KinectParams* p) { p->pattern_seed = n.Unsigned(); }},
  };
  return fields;
}

KinectParams ParseParams(const std::optional<Node>& n) {
  KinectParams p;
  if (!n) return p;
  std::vector<std::string> keys;
  for (const auto& f : ParamFields()) keys.push_back(f.key);
  n->ExpectMap(keys);
  if (auto nm = n->Find("near_mode")) {
    p.near_mode = nm->Bool();
    if (p.near_mode) {
      p.depth_min_m = 0.4;
      p.depth_max_m = 3.0;
    }
  }
  for (const auto& f : ParamFields())
    if (auto child = n->Find(f.key)) f.parse(*child, &p);
  try {
    p.Check();
  } catch (const InputError& e) {
    n->Fail(e.what());
  }
  return p;
}

bool IsInside(const fs::path& file, const fs::path& root) {
  std::error_code ec;
  const fs::path r = fs::weakly_canonical(root, ec);
  if (ec) return false;
  auto f = file.begin();
  for (auto it = r.begin(); it != r.end(); ++it, ++f) {
    if (it->empty()) continue;  // trailing separator
    if (f == file.end() || *f != *it) return false;
  }
  return true;
}

// Whether a world point lies inside a (closed) object at its static pose: exact for the
// primitives, by the parity of ray crossings (a majority over three axes) for meshes.
bool Contains(const ObjectSpec& o, const Eigen::Vector3d& world_point) {
  const Eigen::Vector3d p = o.pose.inverse() * world_point;
  const ShapeSpec& s = o.shape;
  switch (s.kind) {
    case ShapeSpec::Kind::kBox:
      return (p.cwiseAbs().array() < 0.5 * s.size.array()).all();
    case ShapeSpec::Kind::kSphere:
      return p.norm() < s.radius;
    case ShapeSpec::Kind::kCylinder:
      return p.head<2>().norm() < s.radius && std::abs(p.z()) < 0.5 * s.height;
    case ShapeSpec::Kind::kPlane:
    case ShapeSpec::Kind::kCheckerboard:
      return false;
    case ShapeSpec::Kind::kMesh:
    case ShapeSpec::Kind::kSkinned:
    case ShapeSpec::Kind::kHuman:
      break;
  }
  if (!o.mesh->Bounds().contains(p.cast<float>())) return false;
  int inside_votes = 0;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    dir[axis] = 1;
    dir += Eigen::Vector3d(0.0123, 0.0071, 0.0037);  // off-axis: no grazing of shared edges
    int crossings = 0;
    for (const MeshPart& part : o.mesh->parts)
      for (const auto& t : part.triangles) {
        // Moller-Trumbore, counting hits with t > 0.
        const Eigen::Vector3d a = part.positions[t[0]].cast<double>(), b = part.positions[t[1]].cast<double>(),
                              c = part.positions[t[2]].cast<double>();
        const Eigen::Vector3d e1 = b - a, e2 = c - a, q = dir.cross(e2);
        const double det = e1.dot(q);
        if (std::abs(det) < 1e-15) continue;
        const Eigen::Vector3d r = p - a;
        const double u = r.dot(q) / det;
        if (u < 0 || u > 1) continue;
        const Eigen::Vector3d w = r.cross(e1);
        const double v = dir.dot(w) / det;
        if (v < 0 || u + v > 1) continue;
        crossings += e2.dot(w) / det > 0;
      }
    inside_votes += crossings % 2;
  }
  return inside_votes >= 2;
}

class Loader {
 public:
  Loader(const fs::path& file, const LoadOptions& options)
      : file_(file), file_str_(file.string()), options_(options) {}

  Scenario Parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw InputError(file_str_ + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                       ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
    }
    Node top(root, "", &file_str_);
    if (!root.IsMap()) top.Fail("a scenario must be a YAML map");
    top.ExpectMap({"name", "description", "seed", "frames", "fps", "sensors", "objects", "lights",
                   "ambient", "light_level", "waved_over", "tasks", "random_poses", "template_capture", "depth_calibration", "version"});
    Scenario s;
    s.file = file_;
    s.yaml = text;
    if (auto v = top.Find("version")) v->Integer(1, 1);
    const Node name = top.Get("name");
    s.name = name.String();
    CheckName(name, s.name);
    if (auto d = top.Find("description")) s.description = d->String();
    if (auto seed = top.Find("seed")) s.seed = seed->Unsigned();
    if (auto f = top.Find("frames")) s.frames = static_cast<int>(f->Integer(1, 10'000'000));
    if (auto f = top.Find("fps")) s.fps = f->InRange(0.1, 1000);
    if (auto a = top.Find("ambient")) {
      if (a->IsSequence()) {
        Color(*a);  // checks the range
        const Eigen::Vector3d c = a->Vec3();  // an RGB ambient: its brightest channel is the level
        s.ambient = c.maxCoeff();
        if (s.ambient > 0) s.ambient_color = c / c.maxCoeff();
      } else {
        s.ambient = a->InRange(0, 1);
      }
    }
    if (auto l = top.Find("light_level")) {
      const std::string level = l->yaml().IsScalar() ? l->yaml().Scalar() : "";
      if (level == "high" || level == "normal" || level == "low") {
        s.light_level = level == "high" ? 2.0 : level == "low" ? 0.3 : 1.0;
      } else {
        double v = 0;
        if (!l->yaml().IsScalar() || !YAML::convert<double>::decode(l->yaml(), v))
          l->Fail("expected high, normal, low or a factor in [0.01, 10]");
        s.light_level = l->InRange(0.01, 10);
      }
    }
    if (auto t = top.Find("tasks")) {
      if (t->SequenceSize() == 0) t->Fail("list at least one task, or leave the key out");
      for (size_t i = 0; i < t->SequenceSize(); ++i) {
        const Node task = t->At(i);
        s.tasks.push_back(task.String());
        if (std::count(s.tasks.begin(), s.tasks.end(), s.tasks.back()) > 1) task.Fail("task listed twice");
      }
    }
    if (auto r = top.Find("random_poses")) s.random_poses = static_cast<int>(r->Integer(0, 1000));
    if (auto t = top.Find("template_capture")) {
      s.template_capture = t->String();
      if (s.template_capture != "sensor" && s.template_capture != "ideal") t->Fail("expected sensor or ideal");
    }
    if (auto c = top.Find("depth_calibration")) {
      const std::string method = c->String();
      if (method != "none" && method != "global_linear" && method != "global_quadratic" && method != "regional_quadratic")
        c->Fail("unknown depth calibration (known: none, global_linear, global_quadratic, regional_quadratic)");
      if (method != "none") s.depth_calibration = method;
    }

    const Node sensors = top.Get("sensors");
    if (sensors.SequenceSize() == 0) sensors.Fail("a scenario needs at least one sensor");
    for (size_t i = 0; i < sensors.SequenceSize(); ++i) s.sensors.push_back(ParseSensor(sensors.At(i)));

    if (auto objects = top.Find("objects"))
      for (size_t i = 0; i < objects->SequenceSize(); ++i) {
        s.objects.push_back(ParseObject(objects->At(i)));
        if (auto p = objects->At(i).Find("parent")) {
          const std::string parent = p->String();
          for (size_t j = 0; j < i; ++j)
            if (s.objects[j].name == parent) s.objects[i].parent = static_cast<int>(j);
          if (s.objects[i].parent < 0) {
            for (size_t j = i; j < objects->SequenceSize(); ++j)
              if (objects->At(j).Has("name") && objects->At(j).yaml()["name"].as<std::string>("") == parent)
                p->Fail("the parent must come before its child in objects");
            p->Fail("no object of that name");
          }
          if (s.objects[i].shape.kind == ShapeSpec::Kind::kPlane) p->Fail("a plane cannot have a parent");
          if (s.objects[i].motion.kind == Motion::Kind::kBallistic)
            p->Fail("a ballistic object falls in the world's frame and cannot have a parent");
        }
      }
    if (s.objects.size() > 65535) top.Fail("at most 65535 objects fit 16-bit labels");

    if (auto lights = top.Find("lights"))
      for (size_t i = 0; i < lights->SequenceSize(); ++i) {
        const Node l = lights->At(i);
        l.ExpectMap({"direction", "intensity", "color"});
        Light light;
        const Node dir = l.Get("direction");
        light.direction = dir.Vec3();
        if (light.direction.norm() < 1e-9) dir.Fail("a light direction must not be zero");
        light.direction.normalize();
        if (auto in = l.Find("intensity")) light.intensity = in->InRange(0, 10);
        if (auto col = l.Find("color")) light.color = Color(*col).cast<double>();
        s.lights.push_back(light);
      }
    if (s.lights.size() > 8) top.Get("lights").Fail("at most 8 lights");

    if (auto w = top.Find("waved_over")) {
      s.waved_over = w->String();
      if (std::none_of(s.objects.begin(), s.objects.end(), [&](const ObjectSpec& o) { return o.identity == s.waved_over; }))
        w->Fail("no object has that identity");
    }

    CheckUnique(top, "sensors", [&](size_t i) { return s.sensors[i].name; }, s.sensors.size());
    CheckUnique(top, "objects", [&](size_t i) { return s.objects[i].name; }, s.objects.size());
    for (size_t i = 0; i < s.sensors.size(); ++i)
      for (size_t j = 0; j < s.objects.size(); ++j)
        if (!s.Moves(static_cast<int>(j)) && s.objects[j].parent < 0 &&
            Contains(s.objects[j], s.sensors[i].world_from_depth.translation())) {
          const Node pose = sensors.At(i).Get("pose");
          (pose.Has("position") ? pose.Get("position") : pose)
              .Fail("the sensor is inside objects[" + std::to_string(j) + "] ('" + s.objects[j].name + "')");
        }
    return s;
  }

 private:
  template <typename NameOf>
  void CheckUnique(const Node& top, const char* list, NameOf name_of, size_t n) {
    std::map<std::string, size_t> first;
    for (size_t i = 0; i < n; ++i) {
      auto [it, inserted] = first.emplace(name_of(i), i);
      if (!inserted)
        top.Get(list).At(i).Get("name").Fail("duplicate name, also used by " + std::string(list) +
                                             "[" + std::to_string(it->second) + "]");
    }
  }

  SensorSpec ParseSensor(const Node& n) {
    n.ExpectMap({"name", "model", "noise", "pose", "motion", "pose_error", "accelerometer", "params"});
    SensorSpec s;
    const Node name = n.Get("name");
    s.name = name.String();
    CheckName(name, s.name);
    // A sensor's name is a directory beside scenario.yaml and sensors.json in a dataset.
    if (s.name.find('.') != std::string::npos) name.Fail("a sensor name may not hold '.'");
    if (auto m = n.Find("model")) {
      s.model = m->String();
      if (s.model != "kinect_v1") m->Fail("unknown sensor model (known: kinect_v1)");
    }
    if (auto noise = n.Find("noise")) {
      s.noise = noise->String();
      const std::vector<std::string> known = NoiseModelNames();
      if (std::find(known.begin(), known.end(), s.noise) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        noise->Fail("unknown noise model (known: " + list + ")");
      }
    }
    s.world_from_depth = ParsePose(n.Get("pose"));
    if (auto m = n.Find("motion")) {
      if (m->Has("ballistic") || m->Has("oscillate")) m->Fail("a sensor moves by keyframes");
      ParseMotion(*m, s.world_from_depth, 0, &s.motion);
    }
    if (auto e = n.Find("pose_error")) {
      e->ExpectMap({"rotation_deg", "translation_m"});
      if (auto r = e->Find("rotation_deg")) s.pose_error.rotation_deg = r->InRange(0, 180);
      if (auto t = e->Find("translation_m")) s.pose_error.translation_m = t->InRange(0, 10);
    }
    if (auto a = n.Find("accelerometer")) {
      if (!a->IsMap()) {
        if (a->String() != "exact") a->Fail("expected 'exact' or a map {bias_deg, noise_deg}");
        s.accelerometer = Accelerometer{0, 0};
      } else {
        a->ExpectMap({"bias_deg", "noise_deg"});
        if (auto b = a->Find("bias_deg")) s.accelerometer.bias_deg = b->InRange(0, 30);
        if (auto z = a->Find("noise_deg")) s.accelerometer.noise_deg = z->InRange(0, 10);
      }
    }
    s.params = ParseParams(n.Find("params"));
    if (s.params.device_seed == 0) s.params.device_seed = Mix64(HashKey(s.name)) | 1;
    return s;
  }

  static Eigen::Vector3f Color(const Node& n) {
    const Eigen::Vector3d rgb = n.Vec3();
    if ((rgb.array() < 0).any() || (rgb.array() > 1).any()) n.Fail("colour components must be in [0, 1]");
    return rgb.cast<float>();
  }

  ObjectSpec ParseObject(const Node& n) {
    n.ExpectMap({"name", "class", "shape", "pose", "material", "motion", "template", "parent", "identity"});
    ObjectSpec o;
    const Node name = n.Get("name");
    o.name = name.String();
    CheckName(name, o.name);
    o.identity = o.name;
    if (auto id = n.Find("identity")) {
      o.identity = id->String();
      CheckName(*id, o.identity);
    }
    const Node cls = n.Get("class");
    const std::string c = cls.String();
    if (c == "background") o.object_class = ObjectClass::kBackground;
    else if (c == "stationary") o.object_class = ObjectClass::kStationary;
    else if (c == "dynamic") o.object_class = ObjectClass::kDynamic;
    else if (c == "human") o.object_class = ObjectClass::kHuman;
    else cls.Fail("unknown class (known: background, stationary, dynamic, human)");
    ParseShape(n.Get("shape"), &o);
    if (auto p = n.Find("pose")) o.pose = ParsePose(*p);
    if (auto m = n.Find("material")) {
      m->ExpectMap({"color", "ir_reflectance", "skin"});
      if (auto col = m->Find("color")) {
        o.material.color = Color(*col);
        o.material.color_given = true;
      }
      if (auto ir = m->Find("ir_reflectance")) o.material.ir_reflectance = static_cast<float>(ir->InRange(0, 1));
      if (auto sk = m->Find("skin")) o.material.skin = sk->Bool();
    }
    if (auto t = n.Find("template")) o.is_template = t->Bool();
    if (o.shape.kind == ShapeSpec::Kind::kHuman && !o.shape.human.clothes.empty()) {
      auto mesh = std::make_shared<Mesh>(*o.mesh);
      mesh->parts[0].colors = HumanVertexColors(*o.skin, o.shape.human.clothes, o.material.color);
      o.mesh = std::move(mesh);
      o.skin_vertices = {HumanSkinVertices(*o.skin)};
    }
    float lowest = 0;
    if (o.mesh->exact_sphere_radius) {
      lowest = -*o.mesh->exact_sphere_radius;
    } else {
      lowest = std::numeric_limits<float>::max();
      const Eigen::Matrix3f r = o.pose.linear().cast<float>();
      for (const auto& part : o.mesh->parts)
        for (const auto& v : part.positions) lowest = std::min(lowest, (r * v).z());
    }
    o.contact_height = -lowest;
    if (auto m = n.Find("motion")) ParseMotion(*m, o.pose, o.contact_height, &o.motion);
    return o;
  }

  void ParseShape(const Node& n, ObjectSpec* o) {
    n.ExpectMap({"box", "sphere", "cylinder", "plane", "mesh", "checkerboard", "skinned", "human"});
    if (n.yaml().size() != 1)
      n.Fail("give exactly one of box, sphere, cylinder, plane, mesh, checkerboard, skinned or human");
    ShapeSpec& s = o->shape;
    if (auto b = n.Find("box")) {
      b->ExpectMap({"size"});
      s.kind = ShapeSpec::Kind::kBox;
      const Node size = b->Get("size");
      s.size = size.Vec3();
      if ((s.size.array() <= 0).any()) size.Fail("box sizes must be positive");
      o->mesh = std::make_shared<Mesh>(MakeBox(s.size));
    } else if (auto sp = n.Find("sphere")) {
      sp->ExpectMap({"radius"});
      s.kind = ShapeSpec::Kind::kSphere;
      s.radius = sp->Get("radius").Positive();
      o->mesh = std::make_shared<Mesh>(MakeSphere(s.radius));
    } else if (auto cy = n.Find("cylinder")) {
      cy->ExpectMap({"radius", "height"});
      s.kind = ShapeSpec::Kind::kCylinder;
      s.radius = cy->Get("radius").Positive();
      s.height = cy->Get("height").Positive();
      o->mesh = std::make_shared<Mesh>(MakeCylinder(s.radius, s.height));
    } else if (auto pl = n.Find("plane")) {
      pl->ExpectMap({"size"});
      s.kind = ShapeSpec::Kind::kPlane;
      const Node size = pl->Get("size");
      const Eigen::Vector2d xy = size.Vector(2);
      if ((xy.array() <= 0).any()) size.Fail("plane sizes must be positive");
      s.size = Eigen::Vector3d(xy.x(), xy.y(), 0);
      o->mesh = std::make_shared<Mesh>(MakePlane(xy));
    } else if (auto cb = n.Find("checkerboard")) {
      cb->ExpectMap({"squares", "square_m"});
      s.kind = ShapeSpec::Kind::kCheckerboard;
      const Node squares = cb->Get("squares");
      if (!squares.IsSequence() || squares.yaml().size() != 2) squares.Fail("expected [cols, rows]");
      // OpenCV finds the inner corners of boards of at least 3 x 3 squares.
      s.board.cols = static_cast<int>(squares.At(0).Integer(3, 64));
      s.board.rows = static_cast<int>(squares.At(1).Integer(3, 64));
      s.board.square_m = cb->Get("square_m").InRange(0.005, 1.0);
      s.size = Eigen::Vector3d(s.board.Size().x(), s.board.Size().y(), 0);
      o->mesh = std::make_shared<Mesh>(MakeCheckerboard(s.board));
    } else if (auto sk = n.Find("skinned")) {
      sk->ExpectMap({"file", "scale", "animation", "speed", "time_offset"});
      s.kind = ShapeSpec::Kind::kSkinned;
      if (auto sc = sk->Find("scale")) s.scale = sc->Positive();
      if (auto a = sk->Find("animation")) s.animation = a->String();
      if (auto sp = sk->Find("speed")) s.speed = sp->InRange(-100, 100);
      if (auto to = sk->Find("time_offset")) s.time_offset = to->InRange(-1e6, 1e6);
      const Node file = sk->Get("file");
      s.mesh_file_as_written = file.String();
      s.mesh_file = ResolveMeshPath(file, s.mesh_file_as_written);
      auto mesh = std::make_shared<Mesh>();
      std::shared_ptr<Skin> skin;
      try {
        skin = std::make_shared<Skin>(LoadSkinnedFile(s.mesh_file, s.scale, s.animation, mesh.get()));
      } catch (const InputError& e) {
        file.Fail(e.what());
      }
      skin->speed = s.speed;
      skin->time_offset_s = s.time_offset;
      PosedMesh posed;
      PoseSkin(*skin, 0.0, &posed);
      *mesh = WithVertices(*mesh, posed);
      o->mesh = std::move(mesh);
      o->skin = std::move(skin);
    } else if (auto hu = n.Find("human")) {
      ParseHuman(*hu, o);
    } else {
      const Node m = n.Get("mesh");
      m.ExpectMap({"file", "scale"});
      s.kind = ShapeSpec::Kind::kMesh;
      if (auto sc = m.Find("scale")) s.scale = sc->Positive();
      const Node file = m.Get("file");
      s.mesh_file_as_written = file.String();
      s.mesh_file = ResolveMeshPath(file, s.mesh_file_as_written);
      const std::string key = s.mesh_file.string() + "|" + std::to_string(s.scale);
      auto it = mesh_cache_.find(key);
      if (it == mesh_cache_.end()) {
        try {
          it = mesh_cache_.emplace(key, std::make_shared<Mesh>(LoadMeshFile(s.mesh_file, s.scale))).first;
        } catch (const InputError& e) {
          file.Fail(e.what());
        }
      }
      o->mesh = it->second;
    }
  }

  void ParseHuman(const Node& n, ObjectSpec* o) {
    n.ExpectMap({"height", "girth", "seat", "wave_hz", "pose", "keyframes", "clothes"});
    ShapeSpec& s = o->shape;
    s.kind = ShapeSpec::Kind::kHuman;
    HumanSpec& h = s.human;
    if (auto v = n.Find("height")) h.height_m = v->InRange(0.5, 2.5);
    if (auto v = n.Find("girth")) h.girth = v->InRange(0.5, 2.0);
    if (auto v = n.Find("seat")) h.seat_m = v->InRange(0.1, 1.2);
    if (auto v = n.Find("wave_hz")) h.wave_hz = v->InRange(0.05, 5.0);
    if (auto c = n.Find("clothes")) {
      if (!c->IsMap()) c->Fail("expected a map of clothes regions to [r, g, b] colours");
      c->ExpectMap(HumanClothesRegions());
      for (const std::string& region : HumanClothesRegions())
        if (auto col = c->Find(region.c_str())) h.clothes[region] = Color(*col);
    }
    if (n.Has("pose") == n.Has("keyframes")) n.Fail("give exactly one of pose or keyframes");
    const auto& poses = HumanPoseNames();
    auto pose_name = [&](const Node& p) {
      const std::string name = p.String();
      if (std::find(poses.begin(), poses.end(), name) == poses.end()) {
        std::string list;
        for (const auto& q : poses) list += (list.empty() ? "" : ", ") + q;
        p.Fail("unknown pose (known: " + list + ")");
      }
      return name;
    };
    if (auto p = n.Find("pose")) {
      h.keys.push_back(HumanKey{0.0, pose_name(*p), {}});
    } else {
      const Node k = n.Get("keyframes");
      if (k.SequenceSize() == 0) k.Fail("at least one keyframe is needed");
      if (k.SequenceSize() > 256) k.Fail("at most 256 keyframes");
      const auto& joints = HumanJointNames();
      for (size_t i = 0; i < k.SequenceSize(); ++i) {
        const Node f = k.At(i);
        f.ExpectMap({"t", "pose", "joints"});
        HumanKey key;
        const Node t = f.Get("t");
        key.t = t.InRange(-1e6, 1e6);
        if (!h.keys.empty() && key.t <= h.keys.back().t) t.Fail("keyframe times must increase strictly");
        key.pose = pose_name(f.Get("pose"));
        if (auto j = f.Find("joints")) {
          if (!j->IsMap()) j->Fail("expected a map of joint names to [x, y, z] angles (deg)");
          j->ExpectMap(joints);
          for (const auto& kv : j->yaml()) {
            const std::string name = kv.first.Scalar();
            const Node angles = j->Get(name.c_str());
            const Eigen::Vector3d a = angles.Vec3();
            if ((a.array().abs() > 360).any()) angles.Fail("joint angles must be in [-360, 360] deg");
            key.joints_deg[name] = a;
          }
        }
        h.keys.push_back(std::move(key));
      }
    }
    auto mesh = std::make_shared<Mesh>();
    o->skin = std::make_shared<Skin>(MakeHuman(h, mesh.get()));
    o->mesh = std::move(mesh);
  }

  fs::path ResolveMeshPath(const Node& n, const std::string& written) {
    if (written.empty()) n.Fail("a mesh file name must not be empty");
    if (written.find('\0') != std::string::npos) n.Fail("a mesh file name must not hold NUL");
    const fs::path raw(written);
    const fs::path dir = file_.parent_path().empty() ? fs::path(".") : file_.parent_path();
    std::error_code ec;
    const fs::path resolved = fs::weakly_canonical(raw.is_absolute() ? raw : dir / raw, ec);
    if (ec) n.Fail("cannot resolve mesh path: " + ec.message());
    bool allowed = IsInside(resolved, dir);
    for (const auto& root : options_.extra_roots) allowed = allowed || IsInside(resolved, root);
    if (!allowed) n.Fail("mesh path leaves the scenario's directory tree");
    if (!fs::exists(resolved, ec)) n.Fail("mesh file not found");
    if (!fs::is_regular_file(resolved, ec)) n.Fail("mesh path is not a regular file");
    constexpr uintmax_t kMaxBytes = 512ull << 20;
    if (fs::file_size(resolved, ec) > kMaxBytes) n.Fail("mesh file is larger than 512 MiB");
    if (fs::file_size(resolved, ec) == 0) n.Fail("mesh file is empty");
    return resolved;
  }

  /// Motion from `pose` (the static pose keyframes default to) for a body whose lowest point is
  /// `contact_height` below its origin.
  void ParseMotion(const Node& n, const Eigen::Isometry3d& pose, double contact_height, Motion* motion) {
    n.ExpectMap({"keyframes", "ballistic", "oscillate"});
    if (n.yaml().size() != 1) n.Fail("give exactly one of keyframes, ballistic or oscillate");
    Motion& m = *motion;
    if (auto o = n.Find("oscillate")) {
      m.kind = Motion::Kind::kOscillate;
      if (o->SequenceSize() == 0) o->Fail("expected a list of swings, at least one");
      if (o->SequenceSize() > 64) o->Fail("at most 64 swings");
      for (size_t i = 0; i < o->SequenceSize(); ++i) {
        const Node w = o->At(i);
        w.ExpectMap({"axis", "pivot", "amplitude_deg", "frequency_hz", "phase_deg", "start", "stop", "translation"});
        Swing swing;
        const Node axis = w.Get("axis");
        const Eigen::Vector3d a = axis.Vec3();
        if (!(a.norm() > 1e-9)) axis.Fail("the axis must not be zero");
        swing.axis = a.normalized();
        if (auto p = w.Find("pivot")) swing.pivot = p->Vec3();
        swing.amplitude_deg = w.Get("amplitude_deg").InRange(0, 180);
        swing.frequency_hz = w.Get("frequency_hz").InRange(0.01, 30);
        if (auto p = w.Find("phase_deg")) swing.phase_deg = p->InRange(-360, 360);
        if (auto b = w.Find("start")) swing.start_s = b->InRange(-1e6, 1e6);
        if (auto e = w.Find("stop")) {
          swing.stop_s = e->InRange(-1e6, 1e6);
          if (swing.stop_s <= swing.start_s) e->Fail("a swing must stop after it starts");
        }
        if (auto d = w.Find("translation")) swing.translation_m = d->Vec3();
        m.swings.push_back(swing);
      }
    } else if (auto k = n.Find("keyframes")) {
      m.kind = Motion::Kind::kKeyframes;
      if (k->SequenceSize() == 0) k->Fail("at least one keyframe is needed");
      for (size_t i = 0; i < k->SequenceSize(); ++i) {
        const Node f = k->At(i);
        f.ExpectMap({"t", "position", "rotation", "quaternion"});
        Keyframe key;
        const Node t = f.Get("t");
        key.t = t.Double();
        if (!m.keyframes.empty() && key.t <= m.keyframes.back().t)
          t.Fail("keyframe times must increase strictly");
        key.position = f.Has("position") ? Eigen::Vector3d(f.Get("position").Vec3()) : Eigen::Vector3d(pose.translation());
        key.rotation = Eigen::Quaterniond(pose.linear());
        if (f.Has("rotation") && f.Has("quaternion")) f.Fail("give at most one of rotation or quaternion");
        if (auto r = f.Find("rotation")) key.rotation = ParseRotation(*r);
        if (auto q = f.Find("quaternion")) key.rotation = ParseQuaternion(*q);
        m.keyframes.push_back(key);
      }
    } else {
      const Node b = n.Get("ballistic");
      b.ExpectMap({"position", "velocity", "restitution", "gravity", "floor_z"});
      m.kind = Motion::Kind::kBallistic;
      Ballistic& bal = m.ballistic;
      bal.position = b.Has("position") ? Eigen::Vector3d(b.Get("position").Vec3()) : Eigen::Vector3d(pose.translation());
      if (auto v = b.Find("velocity")) bal.velocity = v->Vec3();
      if (auto e = b.Find("restitution")) bal.restitution = e->InRange(0, 1);
      if (auto g = b.Find("gravity")) bal.gravity = g->InRange(1e-3, 1000);
      if (auto f = b.Find("floor_z")) bal.floor_z = f->Double();
      if (bal.position.z() - contact_height < bal.floor_z - 1e-6)
        b.Fail("the body starts below the floor (its lowest point is " +
               std::to_string(bal.position.z() - contact_height) + " m)");
    }
  }

  fs::path file_;
  std::string file_str_;
  const LoadOptions& options_;
  std::map<std::string, std::shared_ptr<const Mesh>> mesh_cache_;
};

}  // namespace

const char* ToString(ObjectClass c) {
  switch (c) {
    case ObjectClass::kBackground: return "background";
    case ObjectClass::kStationary: return "stationary";
    case ObjectClass::kDynamic: return "dynamic";
    case ObjectClass::kHuman: return "human";
  }
  return "?";
}

const char* ToString(ShapeSpec::Kind k) {
  switch (k) {
    case ShapeSpec::Kind::kBox: return "box";
    case ShapeSpec::Kind::kSphere: return "sphere";
    case ShapeSpec::Kind::kCylinder: return "cylinder";
    case ShapeSpec::Kind::kPlane: return "plane";
    case ShapeSpec::Kind::kMesh: return "mesh";
    case ShapeSpec::Kind::kCheckerboard: return "checkerboard";
    case ShapeSpec::Kind::kSkinned: return "skinned";
    case ShapeSpec::Kind::kHuman: return "human";
  }
  return "?";
}

uint16_t Scenario::LabelOf(const std::string& object_name) const {
  for (size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == object_name) return static_cast<uint16_t>(i + 1);
  return 0;
}

bool Scenario::HasSkin() const {
  for (const ObjectSpec& o : objects)
    if (o.material.skin || !o.skin_vertices.empty()) return true;
  return false;
}

bool Scenario::Moves(int o) const {
  const ObjectSpec& object = objects[static_cast<size_t>(o)];
  return object.motion.kind != Motion::Kind::kStatic || object.skin != nullptr ||
         (object.parent >= 0 && Moves(object.parent));
}

Scenario ParseScenario(const std::string& yaml, const fs::path& file, const LoadOptions& options) {
  return Loader(file, options).Parse(yaml);
}

Scenario LoadScenario(const fs::path& file, const LoadOptions& options) {
  std::error_code ec;
  KINSIM_THROW_UNLESS(fs::exists(file, ec), file.string(), ": scenario file not found");
  KINSIM_THROW_UNLESS(fs::is_regular_file(file, ec), file.string(), ": not a regular file");
  KINSIM_THROW_UNLESS(fs::file_size(file, ec) <= (16u << 20), file.string(),
                      ": scenario file is larger than 16 MiB");
  const std::string text = ReadFile(file);
  KINSIM_THROW_UNLESS(text.find('\0') == std::string::npos, file.string(),
                      ": not a text file (holds NUL bytes)");
  Scenario s = ParseScenario(text, file, options);
  KINSIM_THROW_UNLESS(s.name == file.stem().string(), file.string(), ": name: must match the file name '",
                      file.stem().string(), "' (got '", s.name, "')");
  return s;
}

}  // namespace kinsim::sim
