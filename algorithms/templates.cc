#include "algorithms/templates.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "core/check.h"

namespace kinsim::algorithms {

namespace fs = std::filesystem;

const Template* TemplateDatabase::Find(const std::string& name) const {
  for (const auto& t : templates)
    if (t.name == name) return &t;
  return nullptr;
}

void SavePcd(const Template& t, const fs::path& file) {
  KINSIM_DEMAND(t.points.size() == t.normals.size());
  std::ostringstream out;
  out.precision(7);
  out << "# .PCD v0.7 - kinsim template " << t.name << "\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n"
      << "SIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH " << t.points.size() << "\nHEIGHT 1\n"
      << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << t.points.size() << "\nDATA ascii\n";
  for (size_t i = 0; i < t.points.size(); ++i)
    out << t.points[i].x() << ' ' << t.points[i].y() << ' ' << t.points[i].z() << ' ' << t.normals[i].x() << ' '
        << t.normals[i].y() << ' ' << t.normals[i].z() << '\n';
  WriteFileAtomic(file, out.str());
}

Template LoadPcd(const fs::path& file) {
  std::istringstream in(ReadFile(file));
  const std::string where = file.string();
  Template t;
  t.name = file.stem().string();
  std::string line;
  std::vector<std::string> fields;
  long points = -1;
  bool data = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "FIELDS") {
      for (std::string f; ls >> f;) fields.push_back(f);
    } else if (key == "POINTS") {
      ls >> points;
    } else if (key == "DATA") {
      std::string kind;
      ls >> kind;
      KINSIM_THROW_UNLESS(kind == "ascii", where, ": DATA ", kind, " is not supported (ascii only)");
      data = true;
      break;
    }
  }
  KINSIM_THROW_UNLESS(data, where, ": not a PCD file (no DATA line)");
  KINSIM_THROW_UNLESS(points >= 0 && points <= 10000000, where, ": POINTS ", points, " is not a valid count");
  const auto index = [&](const char* name) {
    const auto it = std::find(fields.begin(), fields.end(), name);
    KINSIM_THROW_UNLESS(it != fields.end(), where, ": FIELDS has no ", name);
    return static_cast<size_t>(it - fields.begin());
  };
  const size_t ix = index("x"), iy = index("y"), iz = index("z");
  const size_t nx = index("normal_x"), ny = index("normal_y"), nz = index("normal_z");
  std::vector<double> v(fields.size());
  for (long p = 0; p < points; ++p) {
    KINSIM_THROW_UNLESS(static_cast<bool>(std::getline(in, line)), where, ": ", p, " of ", points, " points");
    std::istringstream ls(line);
    for (auto& x : v) KINSIM_THROW_UNLESS(static_cast<bool>(ls >> x) && std::isfinite(x), where, ": point ", p, " is malformed");
    t.points.emplace_back(v[ix], v[iy], v[iz]);
    t.normals.push_back(Eigen::Vector3f(v[nx], v[ny], v[nz]).normalized());
  }
  t.diameter_m = Diameter(t.points);
  return t;
}

TemplateDatabase LoadTemplateDatabase(const fs::path& dir) {
  std::error_code ec;
  KINSIM_THROW_UNLESS(fs::is_directory(dir, ec), dir.string(), ": not a template directory");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  TemplateDatabase db;
  for (const auto& f : files) db.templates.push_back(LoadPcd(f));
  return db;
}

double Diameter(const std::vector<Eigen::Vector3f>& points) {
  const size_t stride = std::max<size_t>(1, points.size() / 4000);
  double best = 0;
  for (size_t i = 0; i < points.size(); i += stride)
    for (size_t j = i + stride; j < points.size(); j += stride)
      best = std::max(best, static_cast<double>((points[i] - points[j]).squaredNorm()));
  return std::sqrt(best);
}

}  // namespace kinsim::algorithms
