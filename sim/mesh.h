#pragma once
/// Triangle meshes: the tessellated primitives and files read through assimp. Both renderers
/// draw these; Embree additionally casts exact spheres for sphere primitives.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/checkerboard.h"

namespace kinsim::sim {

/// An 8-bit RGB texture, rows top to bottom.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
};

/// One material's worth of triangles. Positions and normals are in the object frame (m).
struct MeshPart {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  // unit, per vertex
  std::vector<Eigen::Vector3f> colors;   // per vertex RGB in [0, 1]; empty when the file has none
  std::vector<Eigen::Vector2f> uvs;      // per vertex; empty unless textured
  std::vector<Eigen::Matrix<uint32_t, 3, 1>> triangles;
  std::shared_ptr<const Texture> texture;   // null unless textured
  std::optional<Eigen::Vector3f> file_color;  // the file material's diffuse colour, if any
};

struct Mesh {
  std::vector<MeshPart> parts;
  /// Set for sphere primitives: Embree casts the exact sphere of this radius at the origin.
  std::optional<float> exact_sphere_radius;

  size_t TriangleCount() const;
  size_t VertexCount() const;
  Eigen::AlignedBox3f Bounds() const;
  /// Largest distance between two vertices (m), BOP's object diameter; exact up to 4000
  /// vertices, over an even subsample beyond.
  double Diameter() const;
};

Mesh MakeBox(const Eigen::Vector3d& size);  // centred on the origin
Mesh MakeSphere(double radius);             // centred on the origin
Mesh MakeCylinder(double radius, double height);  // axis z, centred on the origin
Mesh MakePlane(const Eigen::Vector2d& size);      // in z = 0, normal +z, centred
/// The board in z = 0 facing +z, its margin included: black (0.05) and white (0.9) squares as
/// vertex colours.
Mesh MakeCheckerboard(const Checkerboard& board);

/// Reads a mesh file through assimp (OBJ, PLY, STL, OFF, glTF, ...), triangulated, with
/// normals generated when the file has none, scaled by `scale`. Vertex colours and textures
/// are kept where the file has them. Throws InputError (without the file name, which the
/// caller adds) when the file cannot be read or holds no triangles.
Mesh LoadMeshFile(const std::filesystem::path& file, double scale);

}  // namespace kinsim::sim
