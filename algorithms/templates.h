#pragma once
/// The template database of seed 000: a clean point cloud with outward normals of every
/// template object, in the object's frame, stored as PCD files (one per template).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace kinsim::algorithms {

struct Template {
  std::string name;                        // the template's name (file stem)
  std::vector<Eigen::Vector3f> points;     // object frame (m)
  std::vector<Eigen::Vector3f> normals;    // unit, outward, per point
  double diameter_m = 0;                   // largest distance between two points
};

struct TemplateDatabase {
  std::vector<Template> templates;
  const Template* Find(const std::string& name) const;
};

/// Writes `t` as an ASCII PCD v0.7 file of x y z normal_x normal_y normal_z (atomically).
void SavePcd(const Template& t, const std::filesystem::path& file);
/// Reads a PCD file written by SavePcd (or any ASCII PCD with those fields). Throws InputError
/// naming the file and what is wrong.
Template LoadPcd(const std::filesystem::path& file);
/// Every *.pcd in `dir`, in name order. Throws InputError when it is not a directory.
TemplateDatabase LoadTemplateDatabase(const std::filesystem::path& dir);

/// The largest pairwise distance (exact for <= 4000 points, else on an even subsample).
double Diameter(const std::vector<Eigen::Vector3f>& points);

}  // namespace kinsim::algorithms
