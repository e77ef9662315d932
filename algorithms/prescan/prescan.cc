#include "algorithms/prescan/prescan.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "algorithms/buckets.h"
#include "algorithms/fusion/fusion.h"
#include "core/check.h"
#include "core/vertex_normals.h"

namespace kinsim::algorithms {

std::vector<ParamField> RoomScanOptions::Fields() {
  std::vector<ParamField> f = VolumeFields(volume);
  f.push_back({"max_tilt_deg", &max_tilt_deg, "a floor's or wall's normal may be this far off up or level (deg)", InOpen(0, 45)});
  f.push_back({"plane_bin_m", &plane_bin_m, "bin of the histograms of heights and wall positions (m)", Above(0)});
  f.push_back({"min_plane_share", &min_plane_share, "a room plane's bin holds this share of the fullest bin at least", InOpenClosed(0, 1)});
  f.push_back({"plane_min_weight", &plane_min_weight, "the room's planes are found on vertices of this weight at least (frames)", AtLeast(0)});
  f.push_back({"room_core_m", &room_core_m, "vertices this close to a room plane, or beyond it, are the room frame (m)", Above(0)});
  f.push_back({"room_distance_m", &room_distance_m,
               "vertices this close to a room plane are the room frame unless furniture reaches them through the mesh (m; at least room_core_m)",
               Above(0)});
  f.push_back({"min_component_vertices", &min_component_vertices, "smaller components are fragments, not furniture", AtLeast(1)});
  f.push_back({"join_distance_m", &join_distance_m, "a piece leaving room_distance_m joins what lies this close (a thin part the fusion broke; m)", Above(0)});
  f.push_back({"merge_distance_m", &merge_distance_m, "a fragment this close to a piece of furniture joins it, else it is dropped (m)", Above(0)});
  return f;
}

void RoomScanOptions::Check() const {
  volume.Check();
  KINSIM_THROW_UNLESS(room_distance_m >= room_core_m, "room_distance_m: expected at least room_core_m (", room_core_m, "; got ",
                      room_distance_m, ")");
}

namespace {

/// The plane (n, d) fitted by least squares to `points`, n turned towards `towards`.
Eigen::Vector4d FitPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& towards) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(towards) < 0) n = -n;
  return {n.x(), n.y(), n.z(), -n.dot(c)};
}

/// Among `values`, the bin of `bin` holding the extreme (the highest when `highest`) with at
/// least `share` of the fullest bin's count; its centre, or NaN without values.
double ExtremeBin(const std::vector<double>& values, double bin, double share, bool highest) {
  if (values.empty()) return std::nan("");
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it;
  const size_t bins = std::min<size_t>(1000000, static_cast<size_t>((*hi_it - lo) / bin) + 1);
  std::vector<int> count(bins, 0);
  for (const double x : values) ++count[std::min(bins - 1, static_cast<size_t>((x - lo) / bin))];
  const int need = std::max(1, static_cast<int>(std::ceil(share * *std::max_element(count.begin(), count.end()))));
  for (size_t k = 0; k < bins; ++k) {
    const size_t b = highest ? bins - 1 - k : k;
    if (count[b] >= need) return lo + (b + 0.5) * bin;
  }
  return std::nan("");
}

/// Disjoint sets of vertices: connected components, joined by mesh edges and by nearness.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Root(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Join(int a, int b) {
    a = Root(a), b = Root(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the root: the set's first vertex
  }

 private:
  std::vector<int> parent_;
};

/// Joins the sets of two vertices not `skip`ped within `reach` of each other, one of them
/// `leader`: single linkage on cells of `reach`, each cell against its 26 neighbours.
void JoinNear(const std::vector<Eigen::Vector3f>& vertices, const std::vector<char>& skip, const std::vector<char>& leader,
              double reach, DisjointSets* sets) {
  const auto key = [&](const Eigen::Vector3i& c) {
    constexpr int64_t kOffset = int64_t{1} << 20;
    return ((c.z() + kOffset) << 42) | ((c.y() + kOffset) << 21) | (c.x() + kOffset);
  };
  const float inv = static_cast<float>(1 / reach), reach2 = static_cast<float>(reach * reach);
  const auto cell = [&](const Eigen::Vector3f& p) { return (p * inv).array().floor().cast<int>().matrix().eval(); };
  std::vector<std::pair<int64_t, int>> keyed;
  for (size_t i = 0; i < vertices.size(); ++i)
    if (!skip[i]) keyed.emplace_back(key(cell(vertices[i])), static_cast<int>(i));
  std::sort(keyed.begin(), keyed.end());
  for (size_t s = 0; s < keyed.size();) {
    size_t e = s;
    while (e < keyed.size() && keyed[e].first == keyed[s].first) ++e;
    const Eigen::Vector3i c = cell(vertices[keyed[s].second]);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int64_t k = key(c + Eigen::Vector3i(dx, dy, dz));
          if (k < keyed[s].first) continue;  // each pair of cells once
          auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(k, -1));
          for (; it != keyed.end() && it->first == k; ++it)
            for (size_t i = s; i < e; ++i)
              if ((leader[keyed[i].second] || leader[it->second]) && sets->Root(keyed[i].second) != sets->Root(it->second) &&
                  (vertices[keyed[i].second] - vertices[it->second]).squaredNorm() <= reach2)
                sets->Join(keyed[i].second, it->second);
        }
    s = e;
  }
}

}  // namespace

std::vector<Eigen::Vector4d> FindRoomPlanes(const std::vector<Eigen::Vector3f>& vertices,
                                            const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& up_in,
                                            const RoomScanOptions& o) {
  const Eigen::Vector3d up = up_in.normalized();
  const double cos_tilt = std::cos(o.max_tilt_deg * M_PI / 180), sin_tilt = std::sin(o.max_tilt_deg * M_PI / 180);
  // One room plane: the extreme bin along `axis` of the vertices whose normal is within the
  // tilt of `facing`, then the plane through the vertices of that bin and its neighbours.
  std::vector<Eigen::Vector4d> planes;
  const auto find = [&](const Eigen::Vector3d& axis, const Eigen::Vector3d& facing, bool highest) {
    std::vector<double> along;
    for (size_t i = 0; i < vertices.size(); ++i)
      if (normals[i].cast<double>().dot(facing) > cos_tilt) along.push_back(vertices[i].cast<double>().dot(axis));
    const double at = ExtremeBin(along, o.plane_bin_m, o.min_plane_share, highest);
    if (std::isnan(at)) return;
    std::vector<Eigen::Vector3d> near;
    for (size_t i = 0; i < vertices.size(); ++i) {
      const Eigen::Vector3d p = vertices[i].cast<double>();
      if (normals[i].cast<double>().dot(facing) > cos_tilt && std::abs(p.dot(axis) - at) <= 1.5 * o.plane_bin_m) near.push_back(p);
    }
    if (near.size() < 3) return;
    Eigen::Vector4d plane = FitPlane(near, facing);
    // Once more on the vertices within a bin of that plane.
    near.clear();
    for (size_t i = 0; i < vertices.size(); ++i) {
      const Eigen::Vector3d p = vertices[i].cast<double>();
      if (normals[i].cast<double>().dot(facing) > cos_tilt && std::abs(plane.head<3>().dot(p) + plane[3]) <= o.plane_bin_m)
        near.push_back(p);
    }
    if (near.size() >= 3) plane = FitPlane(near, facing);
    planes.push_back(plane);
  };
  find(up, up, false);   // the floor: the lowest surface facing up
  find(up, -up, true);   // the ceiling: the highest facing down
  // The walls' directions: the fullest angle of the level normals, modulo 90 degrees.
  const Eigen::Vector3d e1 = (std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(up).normalized();
  const Eigen::Vector3d e2 = up.cross(e1);
  constexpr int kAngleBins = 90;
  std::vector<int> count(kAngleBins, 0);
  std::vector<double> angle;
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d n = normals[i].cast<double>();
    if (n.squaredNorm() == 0 || std::abs(n.dot(up)) > sin_tilt) continue;
    double a = std::atan2(n.dot(e2), n.dot(e1)) * 180 / M_PI;
    a = std::fmod(a + 360, 90.0);
    angle.push_back(a);
    ++count[std::min(kAngleBins - 1, static_cast<int>(a))];
  }
  if (angle.empty()) return planes;
  const int peak = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  // The mean angle within 3 degrees of the peak (on the circle of 90 degrees).
  double sum = 0;
  int n = 0;
  for (double a : angle) {
    double d = std::remainder(a - (peak + 0.5), 90.0);
    if (std::abs(d) <= 3) sum += d, ++n;
  }
  const double theta = (peak + 0.5 + sum / n) * M_PI / 180;
  const Eigen::Vector3d a = std::cos(theta) * e1 + std::sin(theta) * e2, b = up.cross(a);
  for (const Eigen::Vector3d& axis : {a, b}) {
    find(axis, -axis, true);  // the wall on the + side faces back into the room
    find(axis, axis, false);
  }
  return planes;
}

void SplitRoom(const RoomScanOptions& o, RoomModel* m) {
  const size_t nv = m->mesh.vertices.size();
  m->part.assign(nv, RoomModel::kDroppedPart);
  m->components = 0;
  // The room frame's core: near a plane, or beyond it; the band: out to room_distance_m.
  std::vector<char> room(nv, 0), band(nv, 0);
  for (size_t i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = m->mesh.vertices[i].cast<double>();
    for (const Eigen::Vector4d& plane : m->planes) {
      const double distance = plane.head<3>().dot(p) + plane[3];
      room[i] |= distance < o.room_core_m;
      band[i] |= distance < o.room_distance_m;
    }
  }
  // Components of the rest, through the triangles whose vertices are all off the core.
  DisjointSets sets(nv);
  const auto root = [&](size_t i) { return sets.Root(static_cast<int>(i)); };
  for (const Eigen::Vector3i& t : m->mesh.triangles)
    if (!room[t[0]] && !room[t[1]] && !room[t[2]]) sets.Join(t[0], t[1]), sets.Join(t[0], t[2]);
  // The pieces that leave the band; one that does not is the room frame's (its noise, a
  // skirting board) unless it lies within join_distance_m of one that does (a lamp's base
  // the noise broke off its pole). Pieces that leave it and are that close are one.
  std::vector<char> leaves_band(nv, 0), leaves(nv, 0);
  for (size_t i = 0; i < nv; ++i)
    if (!room[i] && !band[i]) leaves_band[root(i)] = 1;
  for (size_t i = 0; i < nv; ++i) leaves[i] = !room[i] && leaves_band[root(i)];
  JoinNear(m->mesh.vertices, room, leaves, o.join_distance_m, &sets);
  std::fill(leaves_band.begin(), leaves_band.end(), 0);
  for (size_t i = 0; i < nv; ++i)
    if (leaves[i]) leaves_band[root(i)] = 1;
  for (size_t i = 0; i < nv; ++i)
    if (!room[i] && !leaves_band[root(i)]) room[i] = 1;
  for (size_t i = 0; i < nv; ++i)
    if (room[i]) m->part[i] = RoomModel::kRoomPart;
  std::vector<int> size(nv, 0), id(nv, 0);
  for (size_t i = 0; i < nv; ++i)
    if (!room[i]) ++size[root(i)];
  for (size_t i = 0; i < nv; ++i) {  // the furniture, numbered by their first vertex
    if (room[i]) continue;
    const int r = root(i);
    if (size[r] < o.min_component_vertices) continue;
    if (id[r] == 0) id[r] = ++m->components;
    m->part[i] = id[r];
  }
  // A fragment joins the piece of furniture within merge_distance_m of it (a thin part the
  // noise broke off: a lamp's pole, a table's leg); else it is dropped.
  std::vector<Eigen::Vector3f> furniture;
  std::vector<int> part_of;
  for (size_t i = 0; i < nv; ++i)
    if (m->part[i] > 0) furniture.push_back(m->mesh.vertices[i]), part_of.push_back(m->part[i]);
  if (furniture.empty()) return;
  BucketGrid grid;
  grid.Build(furniture, static_cast<float>(o.merge_distance_m));
  const float reach2 = static_cast<float>(o.merge_distance_m * o.merge_distance_m);
  std::vector<int> joins(nv, 0);  // per fragment root: the part it joins, 0 none
  for (size_t i = 0; i < nv; ++i) {
    if (room[i] || m->part[i] > 0) continue;
    const int r = root(i);
    if (joins[r] > 0) continue;
    const int j = grid.Nearest(m->mesh.vertices[i], reach2);
    if (j >= 0) joins[r] = part_of[j];
  }
  for (size_t i = 0; i < nv; ++i)
    if (!room[i] && m->part[i] == RoomModel::kDroppedPart) {
      const int to = joins[root(i)];
      if (to > 0) m->part[i] = to;
    }
}

namespace {

class RoomScan final : public RoomScanner {
 public:
  explicit RoomScan(const RoomScanOptions& o) : o_(o), volume_(o.volume) {}

  void AddFrame(const RgbdFrame& frame) override {
    if (frame.depth_m.empty()) return;
    up_ -= frame.world_from_depth.linear() * frame.down.cast<double>();
    const bool colour = !frame.rgb.empty();
    if (colour) RegisterColor(frame, &color_);
    volume_.Integrate(frame.depth_m, frame.depth_camera, frame.world_from_depth, colour ? &color_ : nullptr);
  }

  RoomModel Finish() override {
    RoomModel m;
    m.mesh = volume_.ExtractMesh();
    const size_t nv = m.mesh.vertices.size();
    m.part.assign(nv, RoomModel::kDroppedPart);
    if (nv == 0) return m;
    const std::vector<Eigen::Vector3f> normals = VertexNormals(m.mesh.vertices, m.mesh.triangles);
    {
      std::vector<Eigen::Vector3f> v, n;  // the vertices resting on enough observations
      for (size_t i = 0; i < nv; ++i)
        if (m.mesh.weights[i] >= o_.plane_min_weight) v.push_back(m.mesh.vertices[i]), n.push_back(normals[i]);
      m.planes = FindRoomPlanes(v, n, up_.squaredNorm() > 0 ? up_ : Eigen::Vector3d::UnitZ(), o_);
    }
    SplitRoom(o_, &m);
    return m;
  }

 private:
  RoomScanOptions o_;
  TsdfVolume volume_;
  Eigen::Vector3d up_ = Eigen::Vector3d::Zero();  // the sum of the frames' accelerometer up, world frame
  Image<Rgb8> color_;
};

}  // namespace

void RegisterPrescan(Registry& registry) {
  AddVariant<RoomScanner, RoomScan>(
      registry, "prescan.room",
      "the pre-scan fused by fusion.tsdf's volume and meshed; the room frame as a box's six planes from histograms of "
      "the level and upright surfaces; the rest split into connected components (seed 001, Sec. 2.3 step 1)",
      RoomScanOptions{});
}

}  // namespace kinsim::algorithms
