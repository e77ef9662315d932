#include "algorithms/fusion/tsdf.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/check.h"

namespace kinsim::algorithms {
namespace {

constexpr int kB = TsdfVolume::kBlock;
constexpr int kVoxels = kB * kB * kB;
constexpr int kOffset = 1 << 20;  // block coordinates are stored offset by this, 21 bits each

int VoxelIndex(int x, int y, int z) { return x + kB * (y + kB * z); }

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// ------------------------------------------------------------------ marching cubes cases

/// Cube corner i sits at (i & 1, i >> 1 & 1, i >> 2 & 1); edge e = 4 axis + k joins corner
/// EdgeBase(e) with the corner one step along `axis`.
struct CubeEdges {
  int base[12], axis[12];
  int Between(int a, int b) const {
    for (int e = 0; e < 12; ++e) {
      const int other = base[e] | (1 << axis[e]);
      if ((base[e] == a && other == b) || (base[e] == b && other == a)) return e;
    }
    return -1;
  }
};

CubeEdges MakeCubeEdges() {
  CubeEdges edges{};
  int e = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int corner = 0; corner < 8; ++corner)
      if (!(corner & (1 << axis))) edges.base[e] = corner, edges.axis[e] = axis, ++e;
  return edges;
}

Eigen::Vector3f CornerOffset(int i) { return Eigen::Vector3f(i & 1, (i >> 1) & 1, (i >> 2) & 1); }

/// The triangles (cube edge triples) of each of the 256 sign cases, derived rather than
/// tabulated: on each face, each edge where the sign changes from outside to inside (walking
/// the face's corners counter-clockwise from outside) is joined to the next edge where it
/// changes back, which on an ambiguous face keeps the two inside corners apart. Both cubes
/// sharing a face join its edges alike, so the surface closes across cubes. The joins chain
/// into loops; each loop is fanned into triangles facing the outside corners.
struct Cases {
  CubeEdges edges;
  std::array<std::vector<std::array<int, 3>>, 256> triangles;
};

Cases MakeCases() {
  Cases cases;
  cases.edges = MakeCubeEdges();
  const CubeEdges& edges = cases.edges;
  // Each face's corners counter-clockwise seen from outside: (u, v) around (0,0) (1,0) (1,1)
  // (0,1) runs counter-clockwise about +axis for (axis, u, v) cyclic, so the face at 0 on the
  // axis takes it reversed.
  std::array<std::array<int, 4>, 6> faces;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const int s = side << axis;
      std::array<int, 4> f = {s, s | (1 << u), s | (1 << u) | (1 << v), s | (1 << v)};
      if (side == 0) std::reverse(f.begin(), f.end());
      faces[2 * axis + side] = f;
    }
  }
  for (int mask = 1; mask < 255; ++mask) {
    const auto inside = [&](int corner) { return (mask >> corner) & 1; };
    int next[12];
    std::fill(next, next + 12, -1);
    for (const auto& f : faces) {
      int edge_at[4];
      for (int k = 0; k < 4; ++k) edge_at[k] = edges.Between(f[k], f[(k + 1) % 4]);
      for (int k = 0; k < 4; ++k) {
        if (inside(f[k]) || !inside(f[(k + 1) % 4])) continue;  // not an entry
        for (int j = 1; j < 4; ++j) {
          const int m = (k + j) % 4;
          if (inside(f[m]) && !inside(f[(m + 1) % 4])) {  // the next exit
            next[edge_at[k]] = edge_at[m];
            break;
          }
        }
      }
    }
    bool used[12] = {};
    for (int start = 0; start < 12; ++start) {
      if (next[start] < 0 || used[start]) continue;
      std::vector<int> loop;
      for (int e = start; !used[e]; e = next[e]) {
        used[e] = true;
        loop.push_back(e);
        KINSIM_DEMAND(next[e] >= 0);
      }
      // On every face the join runs from entry to exit with the inside corners on the same
      // hand, so all loops turn alike about the inside; Orient below makes them face out.
      for (size_t i = 1; i + 1 < loop.size(); ++i) cases.triangles[mask].push_back({loop[0], loop[i], loop[i + 1]});
    }
  }
  // Facing: the single loop of corner 0 alone inside must turn counter-clockwise about the
  // outside direction (1, 1, 1); if it does not, every loop is reversed.
  const auto mid = [&](int e) -> Eigen::Vector3f { return CornerOffset(edges.base[e]) + 0.5f * Eigen::Vector3f::Unit(edges.axis[e]); };
  const auto& t = cases.triangles[1][0];
  if ((mid(t[1]) - mid(t[0])).cross(mid(t[2]) - mid(t[0])).dot(Eigen::Vector3f::Ones()) < 0)
    for (auto& triangles : cases.triangles)
      for (auto& tri : triangles) std::swap(tri[1], tri[2]);
  return cases;
}

const Cases& MarchingCases() {
  static const Cases cases = MakeCases();
  return cases;
}

/// The depth at sub-pixel (uf, vf) interpolated between its four pixels when all four return
/// and lie within `reach` of each other (one surface); `nearest` otherwise. Sampling the nearest
/// pixel alone errs by the surface's slope times up to half a pixel: centimetres at grazing
/// incidence.
float Bilinear(const Image<float>& depth, float uf, float vf, float nearest, float reach) {
  if (!(uf >= 0.f && vf >= 0.f)) return nearest;
  const int u0 = static_cast<int>(uf), v0 = static_cast<int>(vf);  // uf, vf >= 0: truncation is floor
  if (u0 + 1 >= depth.width() || v0 + 1 >= depth.height()) return nearest;
  const float d00 = depth(u0, v0), d10 = depth(u0 + 1, v0), d01 = depth(u0, v0 + 1), d11 = depth(u0 + 1, v0 + 1);
  const float lo = std::min(std::min(d00, d10), std::min(d01, d11)), hi = std::max(std::max(d00, d10), std::max(d01, d11));
  if (!(lo > 0.f) || hi - lo > reach) return nearest;
  const float a = uf - u0, b = vf - v0;
  return (1 - b) * ((1 - a) * d00 + a * d10) + b * ((1 - a) * d01 + a * d11);
}

}  // namespace

void TsdfOptions::Check() const {
  KINSIM_THROW_UNLESS(std::isfinite(voxel_m) && voxel_m > 0 && voxel_m <= 1, "voxel_m: expected a number in (0, 1] (got ", voxel_m, ")");
  KINSIM_THROW_UNLESS(std::isfinite(truncation_m) && truncation_m >= voxel_m && truncation_m <= 1,
                      "truncation_m: expected a number in [voxel_m, 1] (got ", truncation_m, ")");
  KINSIM_THROW_UNLESS(std::isfinite(max_weight) && max_weight >= 1, "max_weight: expected a number >= 1 (got ", max_weight, ")");
  KINSIM_THROW_UNLESS(std::isfinite(min_weight) && min_weight > 0 && min_weight <= max_weight,
                      "min_weight: expected a number in (0, max_weight] (got ", min_weight, ")");
  KINSIM_THROW_UNLESS(std::isfinite(depth_max_m) && depth_max_m > 0, "depth_max_m: expected a positive number (got ", depth_max_m, ")");
  KINSIM_THROW_UNLESS(std::isfinite(max_incidence_deg) && max_incidence_deg > 0 && max_incidence_deg <= 90,
                      "max_incidence_deg: expected a number in (0, 90] (got ", max_incidence_deg, ")");
  KINSIM_THROW_UNLESS(std::isfinite(steep_weight) && steep_weight > 0 && steep_weight <= 1,
                      "steep_weight: expected a number in (0, 1] (got ", steep_weight, ")");
  KINSIM_THROW_UNLESS(std::isfinite(sample_coverage) && sample_coverage > 0 && sample_coverage <= 1,
                      "sample_coverage: expected a number in (0, 1] (got ", sample_coverage, ")");
}

TsdfVolume::TsdfVolume(const TsdfOptions& options) : o_(options) { o_.Check(); }

TsdfVolume::Key TsdfVolume::KeyOf(int bx, int by, int bz) {
  return static_cast<Key>(bx + kOffset) | static_cast<Key>(by + kOffset) << 21 | static_cast<Key>(bz + kOffset) << 42;
}

Eigen::Vector3i TsdfVolume::CoordsOf(Key key) {
  const Key m = (Key(1) << 21) - 1;
  return {static_cast<int>(key & m) - kOffset, static_cast<int>((key >> 21) & m) - kOffset,
          static_cast<int>((key >> 42) & m) - kOffset};
}

const TsdfVolume::Block* TsdfVolume::Find(int bx, int by, int bz) const {
  const auto it = index_.find(KeyOf(bx, by, bz));
  return it == index_.end() ? nullptr : &blocks_[it->second];
}

uint32_t TsdfVolume::Touch(Key key) {
  auto [it, inserted] = index_.try_emplace(key, static_cast<uint32_t>(blocks_.size()));
  if (inserted) {
    blocks_.emplace_back();
    Block& b = blocks_.back();
    std::fill(std::begin(b.tsdf), std::end(b.tsdf), 1.f);
    std::fill(std::begin(b.weight), std::end(b.weight), 0.f);
    for (auto& c : b.rgb) c[0] = c[1] = c[2] = 0.5f;
    keys_.push_back(key);
  }
  return it->second;
}

void TsdfVolume::IntegratePoints(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                                 const std::vector<Eigen::Vector3f>& colors, double radius_m) {
  KINSIM_THROW_UNLESS(normals.size() == points.size() && (colors.empty() || colors.size() == points.size()), "fusion: ",
                      points.size(), " points with ", normals.size(), " normals and ", colors.size(), " colours");
  KINSIM_THROW_UNLESS(radius_m > 0, "fusion: a splat radius of ", radius_m, " m");
  const double reach_m = ((1 << 19) - 2 * kB) * o_.voxel_m;
  const float vs = static_cast<float>(o_.voxel_m), trunc = static_cast<float>(o_.truncation_m);
  const float radius = static_cast<float>(radius_m), r2 = radius * radius, extent = std::max(trunc, radius);
  const float max_weight = static_cast<float>(o_.max_weight), inv_trunc = 1.f / trunc;
  Key last_key = ~Key(0);
  uint32_t last = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    const Eigen::Vector3f& n = normals[i];
    if (!p.allFinite() || !n.allFinite() || p.cwiseAbs().maxCoeff() + extent >= reach_m) continue;
    // The voxels whose centres ((g + 0.5) vs) lie within `extent` of p on every axis.
    const Eigen::Vector3i lo = ((p.array() - extent) / vs - 0.5f).ceil().cast<int>();
    const Eigen::Vector3i hi = ((p.array() + extent) / vs - 0.5f).floor().cast<int>();
    for (int gz = lo.z(); gz <= hi.z(); ++gz)
      for (int gy = lo.y(); gy <= hi.y(); ++gy)
        for (int gx = lo.x(); gx <= hi.x(); ++gx) {
          const Eigen::Vector3f d = Eigen::Vector3f(gx + 0.5f, gy + 0.5f, gz + 0.5f) * vs - p;
          const float s = n.dot(d), lateral2 = d.squaredNorm() - s * s;
          if (std::abs(s) > trunc || lateral2 > r2) continue;
          const int bx = FloorDiv(gx, kB), by = FloorDiv(gy, kB), bz = FloorDiv(gz, kB);
          const Key key = KeyOf(bx, by, bz);
          if (key != last_key) last = Touch(key), last_key = key;
          Block& b = blocks_[last];
          const int k = VoxelIndex(gx - kB * bx, gy - kB * by, gz - kB * bz);
          const float wt = b.weight[k], add = 1.f - lateral2 / r2, sum = wt + add;
          if (!(add > 0.f)) continue;
          b.tsdf[k] = (b.tsdf[k] * wt + add * s * inv_trunc) / sum;
          if (!colors.empty())
            for (int ch = 0; ch < 3; ++ch) b.rgb[k][ch] = (b.rgb[k][ch] * wt + add * colors[i][ch]) / sum;
          b.weight[k] = std::min(sum, max_weight);
        }
  }
}

void TsdfVolume::Integrate(const Image<float>& depth, const PinholeCamera& camera, const Eigen::Isometry3d& world_from_depth,
                           const Image<Rgb8>* color) {
  KINSIM_THROW_UNLESS(depth.width() == camera.width && depth.height() == camera.height, "fusion: a ", depth.width(), " x ",
                      depth.height(), " depth map for a ", camera.width, " x ", camera.height, " camera");
  KINSIM_THROW_UNLESS(!color || (color->width() == depth.width() && color->height() == depth.height()),
                      "fusion: the colour image is not the depth map's size");
  const double reach_m = ((1 << 19) - 2 * kB) * o_.voxel_m;  // the edge keys' 20-bit voxel coordinates
  KINSIM_THROW_UNLESS(world_from_depth.translation().cwiseAbs().maxCoeff() + o_.depth_max_m + o_.truncation_m < reach_m,
                      "fusion: the camera at ", world_from_depth.translation().transpose(), " m sees beyond the volume's +-",
                      reach_m, " m about the world origin");
  const float vs = static_cast<float>(o_.voxel_m), trunc = static_cast<float>(o_.truncation_m);
  const float block_m = vs * kB, depth_max = static_cast<float>(o_.depth_max_m);
  const Eigen::Matrix3f r = world_from_depth.linear().cast<float>();
  const Eigen::Vector3f t = world_from_depth.translation().cast<float>();
  const int w = depth.width(), h = depth.height();

  // Each column's and row's ray slope, as PinholeCamera::Unproject computes it (the same
  // floats: two divisions per point saved, not a bit changed).
  ray_x_.resize(w), ray_y_.resize(h);
  for (int u = 0; u < w; ++u) ray_x_[u] = static_cast<float>((u - camera.cx) / camera.fx);
  for (int v = 0; v < h; ++v) ray_y_[v] = static_cast<float>((v - camera.cy) / camera.fy);
  const float* ray_x = ray_x_.data();
  const float* ray_y = ray_y_.data();
  const auto unproject = [ray_x, ray_y](int u, int v, float z) { return Eigen::Vector3f(ray_x[u] * z, ray_y[v] * z, z); };

  // Steep pixels: the normal from the points kStep px away each way (central differences,
  // one-sided at a hole or a jump beyond the truncation; none without a neighbour either way:
  // kept). Two pixels, so that a quantized depth's steps do not tilt every normal.
  if (steep_.width() != w || steep_.height() != h) steep_ = Image<uint8_t>(w, h);
  const float cos_max = static_cast<float>(std::cos(o_.max_incidence_deg * M_PI / 180));
  const bool check_incidence = o_.max_incidence_deg < 90;
  constexpr int kStep = 2;
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      uint8_t* steep = steep_.row(v);
      for (int u = 0; u < w; ++u) {
        steep[u] = 0;
        const float z = depth(u, v);
        if (!check_incidence || !(z > 0.f)) continue;
        const auto along = [&](int du, int dv, Eigen::Vector3f* diff) {
          const auto near = [&](int uu, int vv) {
            if (uu < 0 || vv < 0 || uu >= w || vv >= h) return false;
            const float zz = depth(uu, vv);
            return zz > 0.f && std::abs(zz - z) <= trunc;
          };
          const bool plus = near(u + du, v + dv), minus = near(u - du, v - dv);
          if (!plus && !minus) return false;
          const Eigen::Vector3f a = plus ? unproject(u + du, v + dv, depth(u + du, v + dv)) : unproject(u, v, z);
          const Eigen::Vector3f b = minus ? unproject(u - du, v - dv, depth(u - du, v - dv)) : unproject(u, v, z);
          *diff = a - b;
          return true;
        };
        Eigen::Vector3f du, dv;
        if (!along(kStep, 0, &du) || !along(0, kStep, &dv)) continue;
        const Eigen::Vector3f n = du.cross(dv), ray = unproject(u, v, 1.f);
        steep[u] = std::abs(n.dot(ray)) < cos_max * n.norm() * ray.norm();
      }
    }
  });

  // The blocks within reach of some measured point: every voxel whose projective distance to
  // a pixel's depth is within the truncation lies within truncation * |ray| of that pixel's
  // point, so the blocks meeting the cube of that half-size around each point.
  // Neighbouring pixels and rows meet the same blocks: a small direct-mapped cache of the keys
  // already listed keeps the list (and its sort) short.
  tbb::enumerable_thread_specific<std::vector<Key>> touched_local;
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& rows) {
    std::vector<Key>& out = touched_local.local();
    Key seen[256];
    std::fill(seen, seen + 256, ~Key(0));
    const auto list = [&](Key key) {
      Key& slot = seen[(key * 0x9e3779b97f4a7c15ULL) >> 56];
      if (slot != key) slot = key, out.push_back(key);
    };
    for (int v = rows.begin(); v < rows.end(); ++v) {
      const float* row = depth.row(v);
      Eigen::Vector3i last_lo(0, 0, 0), last_hi(-1, -1, -1);  // the previous pixel's blocks
      for (int u = 0; u < w; ++u) {
        const float z = row[u];
        if (!(z > 0.f) || z > depth_max) continue;
        const Eigen::Vector3f ray = unproject(u, v, 1.f);
        const Eigen::Vector3f p = r * (ray * z) + t;
        const float reach = trunc * ray.norm();
        const Eigen::Vector3i lo = ((p.array() - reach) / block_m).floor().cast<int>();
        const Eigen::Vector3i hi = ((p.array() + reach) / block_m).floor().cast<int>();
        if (lo == last_lo && hi == last_hi) continue;
        last_lo = lo, last_hi = hi;
        for (int bz = lo.z(); bz <= hi.z(); ++bz)
          for (int by = lo.y(); by <= hi.y(); ++by)
            for (int bx = lo.x(); bx <= hi.x(); ++bx) list(KeyOf(bx, by, bz));
      }
    }
  });
  std::vector<Key> touched;
  for (const auto& local : touched_local) touched.insert(touched.end(), local.begin(), local.end());
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  std::vector<uint32_t> update;
  update.reserve(touched.size());
  for (const Key key : touched) update.push_back(Touch(key));

  // Each touched voxel against the pixel its centre projects to.
  const Eigen::Isometry3f depth_from_world = world_from_depth.inverse().cast<float>();
  const Eigen::Matrix3f rd = depth_from_world.linear();
  const Eigen::Vector3f td = depth_from_world.translation();
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const float max_weight = static_cast<float>(o_.max_weight), inv_trunc = 1.f / trunc;
  const float steep_weight = static_cast<float>(o_.steep_weight);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, update.size(), 4), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      Block& b = blocks_[update[i]];
      const Eigen::Vector3i bc = CoordsOf(keys_[update[i]]) * kB;
      const Eigen::Vector3f step = rd.col(0) * vs;  // one voxel along x, in the camera frame
      for (int z = 0; z < kB; ++z)
        for (int y = 0; y < kB; ++y) {
          const Eigen::Vector3f row_start =
              rd * Eigen::Vector3f((bc.x() + 0.5f) * vs, (bc.y() + y + 0.5f) * vs, (bc.z() + z + 0.5f) * vs) + td;
          // The row's eight centres projected at once (a loop the compiler vectorizes; the
          // same operations per voxel as one at a time), then each against its pixel.
          float pz[kB], ufs[kB], vfs[kB], ray[kB];
          for (int x = 0; x < kB; ++x) {
            const float fxv = static_cast<float>(x);
            const float px = row_start.x() + fxv * step.x(), py = row_start.y() + fxv * step.y();
            pz[x] = row_start.z() + fxv * step.z();
            const float iz = 1.f / pz[x];
            ufs[x] = fx * px * iz + cx, vfs[x] = fy * py * iz + cy;
            ray[x] = std::sqrt(px * px + py * py + pz[x] * pz[x]) * iz;  // the line of sight per unit of depth
          }
          for (int x = 0; x < kB; ++x) {
            if (pz[x] <= 0.f) continue;
            const float uf = ufs[x], vf = vfs[x];
            // Truncation rounds as floor from -0.5 up (std::floor is a libm call on baseline x86-64).
            if (!(uf >= -0.5f && vf >= -0.5f && uf < w - 0.5f && vf < h - 0.5f)) continue;
            const int u = static_cast<int>(uf + 0.5f), v = static_cast<int>(vf + 0.5f);
            float d = depth(u, v);
            if (!(d > 0.f) || d > depth_max) continue;
            d = Bilinear(depth, uf, vf, d, trunc);
            const float sdf = (d - pz[x]) * ray[x];
            if (sdf < -trunc) continue;
            const int k = VoxelIndex(x, y, z);
            const float wt = b.weight[k], add = steep_(u, v) ? steep_weight : 1.f, sum = wt + add;
            b.tsdf[k] = (b.tsdf[k] * wt + add * std::min(1.f, sdf * inv_trunc)) / sum;
            if (color) {
              const Rgb8& c = (*color)(u, v);
              const float in[3] = {c.r / 255.f, c.g / 255.f, c.b / 255.f};
              for (int ch = 0; ch < 3; ++ch) b.rgb[k][ch] = (b.rgb[k][ch] * wt + add * in[ch]) / sum;
            }
            b.weight[k] = std::min(sum, max_weight);
          }
        }
    }
  });
}

std::pair<float, float> TsdfVolume::At(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d g = (world / o_.voxel_m).array().floor();
  const int gx = static_cast<int>(g.x()), gy = static_cast<int>(g.y()), gz = static_cast<int>(g.z());
  const Block* b = Find(FloorDiv(gx, kB), FloorDiv(gy, kB), FloorDiv(gz, kB));
  if (!b) return {static_cast<float>(o_.truncation_m), 0.f};
  const int k = VoxelIndex(gx - kB * FloorDiv(gx, kB), gy - kB * FloorDiv(gy, kB), gz - kB * FloorDiv(gz, kB));
  return {b->tsdf[k] * static_cast<float>(o_.truncation_m), b->weight[k]};
}

bool TsdfVolume::Sample(const Eigen::Vector3d& world, double* distance, Eigen::Vector3d* gradient) const {
  const Eigen::Vector3d q = world / o_.voxel_m - Eigen::Vector3d::Constant(0.5);  // in voxel centres
  const Eigen::Vector3d lo = q.array().floor();
  const Eigen::Vector3d f = q - lo;
  const int x0 = static_cast<int>(lo.x()), y0 = static_cast<int>(lo.y()), z0 = static_cast<int>(lo.z());
  double value[8];
  int observed = 0;  // a bit per corner
  for (int c = 0; c < 8; ++c) {
    const int gx = x0 + (c & 1), gy = y0 + (c >> 1 & 1), gz = z0 + (c >> 2);
    const int bx = FloorDiv(gx, kB), by = FloorDiv(gy, kB), bz = FloorDiv(gz, kB);
    const Block* b = Find(bx, by, bz);
    const int k = b ? VoxelIndex(gx - kB * bx, gy - kB * by, gz - kB * bz) : 0;
    if (!b || !(b->weight[k] > 0.f)) {
      if (o_.sample_coverage >= 1) return false;
      value[c] = 0;
      continue;
    }
    value[c] = b->tsdf[k] * o_.truncation_m;
    observed |= 1 << c;
  }
  if (observed != 0xff) return SampleObserved(value, observed, f, distance, gradient);
  const auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  // Along x, then y, then z; the gradient from the same corners' differences.
  const double v00 = lerp(value[0], value[1], f.x()), v10 = lerp(value[2], value[3], f.x());
  const double v01 = lerp(value[4], value[5], f.x()), v11 = lerp(value[6], value[7], f.x());
  const double v0 = lerp(v00, v10, f.y()), v1 = lerp(v01, v11, f.y());
  *distance = lerp(v0, v1, f.z());
  const double dx00 = value[1] - value[0], dx10 = value[3] - value[2], dx01 = value[5] - value[4], dx11 = value[7] - value[6];
  const double dx = lerp(lerp(dx00, dx10, f.y()), lerp(dx01, dx11, f.y()), f.z());
  const double dy = lerp(v10 - v00, v11 - v01, f.z());
  const double dz = v1 - v0;
  *gradient = Eigen::Vector3d(dx, dy, dz) / o_.voxel_m;
  return true;
}

bool TsdfVolume::SampleObserved(const double* value, int observed, const Eigen::Vector3d& f, double* distance,
                                Eigen::Vector3d* gradient) const {
  // D = N / W over the observed corners c, N = sum w_c v_c, W = sum w_c, w_c trilinear.
  double n = 0, w = 0;
  Eigen::Vector3d dn = Eigen::Vector3d::Zero(), dw = Eigen::Vector3d::Zero();
  for (int c = 0; c < 8; ++c) {
    if (!(observed >> c & 1)) continue;
    const double sx = c & 1 ? 1 : -1, sy = c >> 1 & 1 ? 1 : -1, sz = c >> 2 ? 1 : -1;
    const double wx = c & 1 ? f.x() : 1 - f.x(), wy = c >> 1 & 1 ? f.y() : 1 - f.y(), wz = c >> 2 ? f.z() : 1 - f.z();
    const Eigen::Vector3d dwc(sx * wy * wz, wx * sy * wz, wx * wy * sz);
    const double wc = wx * wy * wz;
    n += wc * value[c], w += wc, dn += dwc * value[c], dw += dwc;
  }
  if (!(w >= o_.sample_coverage) || !(w > 0)) return false;
  *distance = n / w;
  *gradient = (dn * w - dw * n) / (w * w * o_.voxel_m);
  return true;
}

ColoredMesh TsdfVolume::ExtractMesh() const {
  const Cases& cases = MarchingCases();
  const float vs = static_cast<float>(o_.voxel_m);
  const float min_weight = static_cast<float>(o_.min_weight);
  ColoredMesh mesh;
  // A vertex per crossed voxel edge: the edge's first voxel (20 bits a coordinate, offset) and axis.
  std::unordered_map<uint64_t, int> vertex_of;
  const auto edge_key = [](const Eigen::Vector3i& g, int axis) {
    const uint64_t m = (uint64_t(1) << 20) - 1, o = uint64_t(1) << 19;
    return ((uint64_t(g.x()) + o) & m) | ((uint64_t(g.y()) + o) & m) << 20 | ((uint64_t(g.z()) + o) & m) << 40 |
           uint64_t(axis) << 60;
  };
  std::vector<uint32_t> order(blocks_.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return keys_[a] < keys_[b]; });
  for (const uint32_t index : order) {
    const Eigen::Vector3i bc = CoordsOf(keys_[index]);
    // The block and its neighbours on the + side: a cube's corners reach one voxel beyond.
    const Block* around[8];
    for (int n = 0; n < 8; ++n) around[n] = Find(bc.x() + (n & 1), bc.y() + ((n >> 1) & 1), bc.z() + ((n >> 2) & 1));
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          float value[8], weight[8];
          const float* rgb[8];
          int mask = 0;
          bool complete = true;
          for (int c = 0; c < 8 && complete; ++c) {
            const int cx = x + (c & 1), cy = y + ((c >> 1) & 1), cz = z + ((c >> 2) & 1);
            const Block* b = around[(cx >= kB) | (cy >= kB) << 1 | (cz >= kB) << 2];
            if (!b) {
              complete = false;
              break;
            }
            const int k = VoxelIndex(cx % kB, cy % kB, cz % kB);
            value[c] = b->tsdf[k], weight[c] = b->weight[k], rgb[c] = b->rgb[k];
            complete = weight[c] >= min_weight;
            mask |= (value[c] < 0.f) << c;
          }
          if (!complete || mask == 0 || mask == 255) continue;
          const Eigen::Vector3i g = bc * kB + Eigen::Vector3i(x, y, z);
          for (const auto& tri : cases.triangles[mask]) {
            Eigen::Vector3i out;
            for (int j = 0; j < 3; ++j) {
              const int e = tri[j], a = cases.edges.base[e], axis = cases.edges.axis[e], b = a | (1 << axis);
              const Eigen::Vector3i ga = g + CornerOffset(a).cast<int>();
              const auto [it, inserted] = vertex_of.try_emplace(edge_key(ga, axis), static_cast<int>(mesh.vertices.size()));
              if (inserted) {
                const float s = value[a] / (value[a] - value[b]);  // the zero crossing, in [0, 1]
                Eigen::Vector3f p = (ga.cast<float>() + Eigen::Vector3f::Constant(0.5f)) * vs;
                p[axis] += s * vs;
                mesh.vertices.push_back(p);
                mesh.colors.emplace_back((1 - s) * rgb[a][0] + s * rgb[b][0], (1 - s) * rgb[a][1] + s * rgb[b][1],
                                         (1 - s) * rgb[a][2] + s * rgb[b][2]);
                mesh.weights.push_back((1 - s) * weight[a] + s * weight[b]);
              }
              out[j] = it->second;
            }
            mesh.triangles.push_back(out);
          }
        }
  }
  return mesh;
}

}  // namespace kinsim::algorithms
