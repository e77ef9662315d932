#include "sim/mesh.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <csignal>
#include <fstream>
#include <functional>
#include <sstream>
#include <limits>
#include <set>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "sim/skin.h"

namespace kinsim::sim {
namespace {

using Tri = Eigen::Matrix<uint32_t, 3, 1>;

void AddQuad(MeshPart* part,
             const Eigen::Vector3f& a,
             const Eigen::Vector3f& b,
             const Eigen::Vector3f& c,
             const Eigen::Vector3f& d) {
  const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
  const uint32_t base = static_cast<uint32_t>(part->positions.size());
  for (const auto& p : {a, b, c, d}) {
    part->positions.push_back(p);
    part->normals.push_back(n);
  }
  part->triangles.push_back(Tri(base, base + 1, base + 2));
  part->triangles.push_back(Tri(base, base + 2, base + 3));
}

// Per-corner normals: the area-weighted mean of the normals of the faces around the corner's
// vertex that lie within 45 degrees of the corner's own face, so that smooth surfaces stay
// smooth and creases (box edges) stay sharp. Corners whose normals differ get their own vertex.
void GenerateNormals(MeshPart* part) {
  const size_t nv = part->positions.size(), nf = part->triangles.size();
  std::vector<Eigen::Vector3f> face_normal(nf);  // length = twice the area
  std::vector<uint32_t> start(nv + 1, 0), faces(3 * nf);
  for (size_t f = 0; f < nf; ++f) {
    const Tri& t = part->triangles[f];
    face_normal[f] = (part->positions[t[1]] - part->positions[t[0]]).cross(part->positions[t[2]] - part->positions[t[0]]);
    for (int c = 0; c < 3; ++c) ++start[t[c] + 1];
  }
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) faces[fill[part->triangles[f][c]]++] = static_cast<uint32_t>(f);

  const float cos_crease = std::cos(45.0f * static_cast<float>(M_PI) / 180.0f);
  MeshPart out;
  out.texture = part->texture;
  out.file_color = part->file_color;
  std::vector<std::vector<std::pair<Eigen::Vector3f, uint32_t>>> made(nv);  // per source vertex
  for (size_t f = 0; f < nf; ++f) {
    Tri corner;
    const Eigen::Vector3f own = face_normal[f].normalized();
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = part->triangles[f][c];
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
        const Eigen::Vector3f& g = face_normal[faces[i]];
        if (g.normalized().dot(own) >= cos_crease) n += g;
      }
      n = n.norm() > 0 ? n.normalized() : (own.allFinite() ? own : Eigen::Vector3f(0, 0, 1));
      uint32_t index = std::numeric_limits<uint32_t>::max();
      for (const auto& [normal, id] : made[v])
        if (normal.dot(n) > 0.9999f) index = id;
      if (index == std::numeric_limits<uint32_t>::max()) {
        index = static_cast<uint32_t>(out.positions.size());
        made[v].emplace_back(n, index);
        out.positions.push_back(part->positions[v]);
        out.normals.push_back(n);
        if (!part->colors.empty()) out.colors.push_back(part->colors[v]);
        if (!part->uvs.empty()) out.uvs.push_back(part->uvs[v]);
      }
      corner[c] = index;
    }
    out.triangles.push_back(corner);
  }
  *part = std::move(out);
}

}  // namespace

size_t Mesh::TriangleCount() const {
  size_t n = 0;
  for (const auto& p : parts) n += p.triangles.size();
  return n;
}

size_t Mesh::VertexCount() const {
  size_t n = 0;
  for (const auto& p : parts) n += p.positions.size();
  return n;
}

Eigen::AlignedBox3f Mesh::Bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& p : parts)
    for (const auto& v : p.positions) box.extend(v);
  return box;
}

double Mesh::Diameter() const {
  if (exact_sphere_radius) return 2.0 * *exact_sphere_radius;
  std::vector<Eigen::Vector3f> pts;
  for (const auto& p : parts) pts.insert(pts.end(), p.positions.begin(), p.positions.end());
  constexpr size_t kMax = 4000;
  if (pts.size() > kMax) {
    std::vector<Eigen::Vector3f> sub;
    sub.reserve(kMax);
    for (size_t i = 0; i < kMax; ++i) sub.push_back(pts[i * pts.size() / kMax]);
    pts.swap(sub);
  }
  float best = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j) best = std::max(best, (pts[i] - pts[j]).squaredNorm());
  return std::sqrt(static_cast<double>(best));
}

Mesh MakeBox(const Eigen::Vector3d& size) {
  const Eigen::Vector3f h = (0.5 * size).cast<float>();
  auto P = [&](float sx, float sy, float sz) {
    return Eigen::Vector3f(sx * h.x(), sy * h.y(), sz * h.z());
  };
  MeshPart part;
  AddQuad(&part, P(-1, -1, 1), P(1, -1, 1), P(1, 1, 1), P(-1, 1, 1));      // +z
  AddQuad(&part, P(-1, 1, -1), P(1, 1, -1), P(1, -1, -1), P(-1, -1, -1));  // -z
  AddQuad(&part, P(1, -1, -1), P(1, 1, -1), P(1, 1, 1), P(1, -1, 1));      // +x
  AddQuad(&part, P(-1, -1, 1), P(-1, 1, 1), P(-1, 1, -1), P(-1, -1, -1));  // -x
  AddQuad(&part, P(-1, 1, -1), P(-1, 1, 1), P(1, 1, 1), P(1, 1, -1));      // +y
  AddQuad(&part, P(-1, -1, -1), P(1, -1, -1), P(1, -1, 1), P(-1, -1, 1));  // -y
  Mesh mesh;
  mesh.parts.push_back(std::move(part));
  return mesh;
}

Mesh MakeSphere(double radius) {
  constexpr int kSlices = 64, kStacks = 32;
  MeshPart part;
  const float r = static_cast<float>(radius);
  for (int i = 0; i <= kStacks; ++i) {
    const double phi = M_PI * i / kStacks;
    for (int j = 0; j <= kSlices; ++j) {
      const double lambda = 2 * M_PI * j / kSlices;
      const Eigen::Vector3f n(std::sin(phi) * std::cos(lambda), std::sin(phi) * std::sin(lambda),
                              std::cos(phi));
      part.positions.push_back(r * n);
      part.normals.push_back(n);
    }
  }
  for (int i = 0; i < kStacks; ++i)
    for (int j = 0; j < kSlices; ++j) {
      const uint32_t a = i * (kSlices + 1) + j, b = a + kSlices + 1;
      if (i != 0) part.triangles.push_back(Tri(a, b, a + 1));
      if (i != kStacks - 1) part.triangles.push_back(Tri(a + 1, b, b + 1));
    }
  Mesh mesh;
  mesh.parts.push_back(std::move(part));
  mesh.exact_sphere_radius = r;
  return mesh;
}

Mesh MakeCylinder(double radius, double height) {
  constexpr int kSegments = 96;
  MeshPart part;
  const float r = static_cast<float>(radius), hz = static_cast<float>(height / 2);
  // Side: a ring of vertex pairs with radial normals.
  for (int j = 0; j <= kSegments; ++j) {
    const double a = 2 * M_PI * j / kSegments;
    const Eigen::Vector3f n(std::cos(a), std::sin(a), 0);
    part.positions.push_back(Eigen::Vector3f(r * n.x(), r * n.y(), -hz));
    part.positions.push_back(Eigen::Vector3f(r * n.x(), r * n.y(), hz));
    part.normals.push_back(n);
    part.normals.push_back(n);
  }
  for (uint32_t j = 0; j < kSegments; ++j) {
    const uint32_t a = 2 * j;
    part.triangles.push_back(Tri(a, a + 2, a + 1));
    part.triangles.push_back(Tri(a + 1, a + 2, a + 3));
  }
  // Caps: fans around a centre vertex.
  for (float side : {-1.0f, 1.0f}) {
    const uint32_t centre = static_cast<uint32_t>(part.positions.size());
    const Eigen::Vector3f n(0, 0, side);
    part.positions.push_back(Eigen::Vector3f(0, 0, side * hz));
    part.normals.push_back(n);
    for (int j = 0; j <= kSegments; ++j) {
      const double a = 2 * M_PI * j / kSegments;
      part.positions.push_back(Eigen::Vector3f(r * std::cos(a), r * std::sin(a), side * hz));
      part.normals.push_back(n);
    }
    for (uint32_t j = 0; j < kSegments; ++j) {
      if (side > 0)
        part.triangles.push_back(Tri(centre, centre + 1 + j, centre + 2 + j));
      else
        part.triangles.push_back(Tri(centre, centre + 2 + j, centre + 1 + j));
    }
  }
  Mesh mesh;
  mesh.parts.push_back(std::move(part));
  return mesh;
}

Mesh MakePlane(const Eigen::Vector2d& size) {
  const float hx = static_cast<float>(size.x() / 2), hy = static_cast<float>(size.y() / 2);
  MeshPart part;
  AddQuad(&part, {-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0});
  Mesh mesh;
  mesh.parts.push_back(std::move(part));
  return mesh;
}

Mesh MakeCheckerboard(const Checkerboard& board) {
  MeshPart part;
  const Eigen::Vector3f white(0.9f, 0.9f, 0.9f), black(0.05f, 0.05f, 0.05f);
  const auto quad = [&](float x0, float y0, float x1, float y1, const Eigen::Vector3f& colour) {
    AddQuad(&part, {x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0});
    for (int k = 0; k < 4; ++k) part.colors.push_back(colour);
  };
  const float s = static_cast<float>(board.square_m);
  const float hx = 0.5f * board.cols * s, hy = 0.5f * board.rows * s;
  for (int j = 0; j < board.rows; ++j)
    for (int i = 0; i < board.cols; ++i)
      quad(-hx + i * s, -hy + j * s, -hx + (i + 1) * s, -hy + (j + 1) * s, (i + j) % 2 ? white : black);
  // The margin: four white strips one square wide.
  quad(-hx - s, -hy - s, hx + s, -hy, white);
  quad(-hx - s, hy, hx + s, hy + s, white);
  quad(-hx - s, -hy, -hx, hy, white);
  quad(hx, -hy, hx + s, hy, white);
  Mesh mesh;
  mesh.parts.push_back(std::move(part));
  return mesh;
}

namespace {

// Header checks assimp does not make: a malformed ASCII PLY header can send its parser into
// an endless loop, and element counts far beyond what the file can hold make it allocate
// without bound. Every PLY and OFF header is checked before assimp sees the file.
void PrecheckHeader(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".gltf" || ext == ".glb") {
    // assimp's glTF importer can spin on files that are not glTF at all.
    std::ifstream in(file, std::ios::binary);
    char head[4] = {0, 0, 0, 0};
    in >> std::ws;
    in.read(head, 4);
    const bool json = head[0] == '{', binary = std::string(head, 4) == "glTF";
    KINSIM_THROW_UNLESS(ext == ".gltf" ? json || binary : binary,
                        "malformed glTF: neither JSON nor a binary glTF container");
    return;
  }
  if (ext != ".ply" && ext != ".off") return;
  std::error_code ec;
  const uintmax_t bytes = std::filesystem::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  KINSIM_THROW_UNLESS(in.good(), "cannot open mesh file");
  auto fail = [](std::string why) {
    for (char& c : why)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
    throw InputError("malformed " + why);
  };
  if (ext == ".off") {
    std::string magic;
    in >> magic;
    if (magic.rfind("OFF", 0) != 0) return;  // let assimp judge variants
    long long nv = -1, nf = -1;
    if (!(in >> nv >> nf) || nv < 0 || nf < 0) fail("OFF header (vertex and face counts)");
    if (static_cast<uintmax_t>(nv) + static_cast<uintmax_t>(nf) > bytes) fail("OFF header: counts exceed the file size");
    return;
  }
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "ply") fail("PLY header: first line is not 'ply'");
  bool format = false;
  unsigned long long elements = 0;
  for (int n = 0; n < 10000 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") {
      if (!format) fail("PLY header: no format line");
      if (elements > bytes) fail("PLY header: element counts exceed the file size");
      return;
    }
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string kind, version;
      words >> kind >> version;
      if ((kind != "ascii" && kind != "binary_little_endian" && kind != "binary_big_endian") || version != "1.0")
        fail("PLY header: bad format line '" + line + "'");
      format = true;
    } else if (key == "element") {
      std::string name;
      long long count = -1;
      if (!(words >> name >> count) || count < 0) fail("PLY header: bad element line '" + line + "'");
      elements += static_cast<unsigned long long>(count);
    } else if (key == "property") {
      static const std::set<std::string> kTypes = {"char",  "uchar",  "short",  "ushort", "int",     "uint",
                                                   "float", "double", "int8",   "uint8",  "int16",   "uint16",
                                                   "int32", "uint32", "float32", "float64"};
      std::string type, a, b, c;
      words >> type >> a;
      if (type == "list") words >> b >> c;
      const bool ok = type == "list" ? kTypes.count(a) && kTypes.count(b) && !c.empty() : kTypes.count(type) && !a.empty();
      if (!ok) fail("PLY header: bad property line '" + line.substr(0, 40) + "'");
    } else {
      fail("PLY header: unknown line '" + line.substr(0, 40) + "'");
    }
  }
  fail("PLY header: no end_header");
}


Mesh LoadMeshInProcess(const std::filesystem::path& file, double scale);
Skin LoadSkinnedInProcess(const std::filesystem::path& file, double scale, const std::string& animation, Mesh* mesh);

// assimp has parsers that crash or loop on some malformed files (found by fuzzing). Each file
// is therefore read once in a child process first: a crash or a hang there becomes a clean
// error here, and only a file the child read cleanly is read in this process.
void ProbeInChild(const std::function<void()>& load) {
  constexpr int kTimeoutMs = 30000;
  int fds[2];
  if (::pipe(fds) != 0) throw RuntimeError("cannot create a pipe to probe a mesh file");
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw RuntimeError("cannot fork to probe a mesh file");
  }
  if (pid == 0) {
    ::close(fds[0]);
    // Die of the signal itself (no crash handler of a sanitizer or fuzzer reporting from here):
    // the parent reads it from the exit status.
    for (int sig : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL}) std::signal(sig, SIG_DFL);
    int code = 0;
    std::string message;
    try {
      load();
    } catch (const std::exception& e) {
      message = e.what();
      code = 2;
    }
    if (!message.empty() && ::write(fds[1], message.data(), message.size()) < 0) code = 3;
    ::_exit(code);
  }
  ::close(fds[1]);
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  std::string message;
  int status = 0;
  bool done = false;
  for (int waited = 0; waited < kTimeoutMs && !done; waited += 2) {
    char buf[512];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) > 0;) message.append(buf, static_cast<size_t>(n));
    done = ::waitpid(pid, &status, WNOHANG) == pid;
    if (!done) ::usleep(2000);
  }
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) > 0;) message.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  if (!done) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    throw InputError("cannot read mesh (the importer did not finish within 30 s)");
  }
  if (WIFSIGNALED(status))
    throw InputError("cannot read mesh (the importer crashed on it, signal " + std::to_string(WTERMSIG(status)) + ")");
  if (WEXITSTATUS(status) != 0) throw InputError(message.empty() ? "cannot read mesh" : message);
}

}  // namespace

Mesh LoadMeshFile(const std::filesystem::path& file, double scale) {
  PrecheckHeader(file);
  ProbeInChild([&] { LoadMeshInProcess(file, 1.0); });
  return LoadMeshInProcess(file, scale);
}

Skin LoadSkinnedFile(const std::filesystem::path& file, double scale, const std::string& animation, Mesh* mesh) {
  PrecheckHeader(file);
  ProbeInChild([&] {
    Mesh unused;
    LoadSkinnedInProcess(file, 1.0, animation, &unused);
  });
  return LoadSkinnedInProcess(file, scale, animation, mesh);
}

namespace {

/// Parses `file`, checks what assimp's post-processing steps take for granted (they abort on
/// out-of-range face indices), then post-processes it with `flags`.
const aiScene* ReadScene(Assimp::Importer* importer, const std::filesystem::path& file, unsigned flags) {
  // Points and lines are dropped; everything else becomes triangles.
  importer->SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer->ReadFile(file.string(), 0);
  if (scene != nullptr) {
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
      const aiMesh* m = scene->mMeshes[mi];
      KINSIM_THROW_UNLESS(m != nullptr && (m->mNumVertices == 0 || m->mVertices != nullptr), "mesh ", mi, " has no vertices");
      for (unsigned f = 0; f < m->mNumFaces; ++f)
        for (unsigned i = 0; i < m->mFaces[f].mNumIndices; ++i)
          KINSIM_THROW_UNLESS(m->mFaces[f].mIndices[i] < m->mNumVertices, "face ", f, " of mesh ", mi,
                              " indexes vertex ", m->mFaces[f].mIndices[i], " of ", m->mNumVertices);
    }
    scene = importer->ApplyPostProcessing(flags);
  }
  if (scene == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    std::string why = importer->GetErrorString();
    if (why.empty()) why = "not a mesh assimp can read";
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw InputError("cannot read mesh (" + why + ")");
  }
  return scene;
}

// Normals missing from the file are made here (GenerateNormals), not by assimp, whose
// smoothing across shared corners darkens boxes.
constexpr unsigned kCommonFlags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                                  aiProcess_FindInvalidData | aiProcess_FindDegenerates | aiProcess_ValidateDataStructure;

/// One aiMesh as a part, its positions scaled by `s`; false when it holds no triangles.
bool PartFromAiMesh(const aiScene* scene, const aiMesh* in, const std::filesystem::path& file, float s, MeshPart* out) {
  if ((in->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0 || in->mNumFaces == 0) return false;
  MeshPart part;
  part.positions.reserve(in->mNumVertices);
  for (unsigned v = 0; v < in->mNumVertices; ++v) {
    const aiVector3D& p = in->mVertices[v];
    const Eigen::Vector3f q(p.x * s, p.y * s, p.z * s);
    KINSIM_THROW_UNLESS(q.allFinite(), "vertex ", v, " is not finite");
    part.positions.push_back(q);
    Eigen::Vector3f n(0, 0, 1);
    if (in->HasNormals()) {
      n = Eigen::Vector3f(in->mNormals[v].x, in->mNormals[v].y, in->mNormals[v].z);
      if (!n.allFinite() || n.norm() < 1e-12f) n = Eigen::Vector3f(0, 0, 1);
      n.normalize();
    }
    part.normals.push_back(n);
    if (in->HasVertexColors(0)) {
      const aiColor4D& c = in->mColors[0][v];
      part.colors.push_back(Eigen::Vector3f(c.r, c.g, c.b).cwiseMax(0.f).cwiseMin(1.f));
    }
  }
  for (unsigned f = 0; f < in->mNumFaces; ++f) {
    const aiFace& face = in->mFaces[f];
    if (face.mNumIndices != 3) continue;
    part.triangles.push_back(Tri(face.mIndices[0], face.mIndices[1], face.mIndices[2]));
  }
  if (part.triangles.empty()) return false;
  for (const Tri& t : part.triangles)
    KINSIM_THROW_UNLESS(t.maxCoeff() < part.positions.size(), "face index out of range");
  if (in->mMaterialIndex < scene->mNumMaterials) {
    const aiMaterial* mat = scene->mMaterials[in->mMaterialIndex];
    aiColor4D diffuse;
    if (mat->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS)
      part.file_color = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b).cwiseMax(0.f).cwiseMin(1.f);
    aiString tex_path;
    if (in->HasTextureCoords(0) && mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex_path) == AI_SUCCESS) {
      cv::Mat img;
      if (const aiTexture* embedded = scene->GetEmbeddedTexture(tex_path.C_Str())) {
        if (embedded->mHeight == 0) {  // compressed (PNG/JPEG) bytes
          const cv::Mat bytes(1, static_cast<int>(embedded->mWidth), CV_8U, embedded->pcData);
          img = cv::imdecode(bytes, cv::IMREAD_COLOR);
        } else {  // raw BGRA texels
          img.create(static_cast<int>(embedded->mHeight), static_cast<int>(embedded->mWidth), CV_8UC3);
          for (int y = 0; y < img.rows; ++y)
            for (int x = 0; x < img.cols; ++x) {
              const aiTexel& t = embedded->pcData[y * img.cols + x];
              img.at<cv::Vec3b>(y, x) = cv::Vec3b(t.b, t.g, t.r);
            }
        }
      } else {
        img = cv::imread((file.parent_path() / tex_path.C_Str()).string(), cv::IMREAD_COLOR);
      }
      KINSIM_THROW_UNLESS(!img.empty(), "cannot read texture '", tex_path.C_Str(), "'");
      cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
      auto tex = std::make_shared<Texture>();
      tex->width = img.cols;
      tex->height = img.rows;
      tex->rgb.assign(img.data, img.data + img.total() * 3);
      part.texture = std::move(tex);
      part.uvs.reserve(in->mNumVertices);
      for (unsigned v = 0; v < in->mNumVertices; ++v)
        part.uvs.push_back(Eigen::Vector2f(in->mTextureCoords[0][v].x, in->mTextureCoords[0][v].y));
    }
  }
  if (!in->HasNormals()) GenerateNormals(&part);
  *out = std::move(part);
  return true;
}

Mesh LoadMeshInProcess(const std::filesystem::path& file, double scale) {
  Assimp::Importer importer;
  // Everything in one flat frame: the nodes' transforms are applied to the vertices.
  const aiScene* scene = ReadScene(&importer, file, kCommonFlags | aiProcess_PreTransformVertices);
  Mesh mesh;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    MeshPart part;
    if (PartFromAiMesh(scene, scene->mMeshes[mi], file, static_cast<float>(scale), &part)) mesh.parts.push_back(std::move(part));
  }
  KINSIM_THROW_UNLESS(!mesh.parts.empty(), "mesh holds no triangles");
  return mesh;
}

Eigen::Affine3d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return Eigen::Affine3d(e);
}

/// Appends `node` and its descendants to the skin's joints (parents first), noting the joint of
/// each mesh (the first node that draws it).
void AddJoints(const aiNode* node, int parent, Skin* skin, std::vector<int>* joint_of_mesh) {
  KINSIM_THROW_UNLESS(skin->joints.size() < 4096, "more than 4096 nodes");
  Joint j;
  j.name = node->mName.C_Str();
  j.parent = parent;
  aiVector3D s, p;
  aiQuaternion q;
  node->mTransformation.Decompose(s, q, p);
  j.position = Eigen::Vector3d(p.x, p.y, p.z);
  j.rotation = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized();
  j.scale = Eigen::Vector3d(s.x, s.y, s.z);
  KINSIM_THROW_UNLESS(j.position.allFinite() && j.rotation.coeffs().allFinite() && j.scale.allFinite(),
                      "node '", j.name, "' has a transform that is not finite");
  const int self = static_cast<int>(skin->joints.size());
  skin->joints.push_back(std::move(j));
  for (unsigned i = 0; i < node->mNumMeshes; ++i)
    if (node->mMeshes[i] < joint_of_mesh->size() && (*joint_of_mesh)[node->mMeshes[i]] < 0)
      (*joint_of_mesh)[node->mMeshes[i]] = self;
  for (unsigned c = 0; c < node->mNumChildren; ++c) AddJoints(node->mChildren[c], self, skin, joint_of_mesh);
}

Skin LoadSkinnedInProcess(const std::filesystem::path& file, double scale, const std::string& animation, Mesh* mesh) {
  Assimp::Importer importer;
  const aiScene* scene = ReadScene(&importer, file, kCommonFlags | aiProcess_LimitBoneWeights);
  KINSIM_THROW_UNLESS(scene->mRootNode != nullptr, "the file has no node hierarchy");
  Skin skin;
  skin.scale = scale;
  std::vector<int> joint_of_mesh(scene->mNumMeshes, -1);
  AddJoints(scene->mRootNode, -1, &skin, &joint_of_mesh);
  auto joint_named = [&](const std::string& name) {
    for (size_t j = 0; j < skin.joints.size(); ++j)
      if (skin.joints[j].name == name) return static_cast<int>(j);
    return -1;
  };
  bool any_bones = false;
  Mesh bind;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* in = scene->mMeshes[mi];
    MeshPart part;
    // Skinning works on the file's own (unscaled) coordinates; the scale applies after it.
    if (!PartFromAiMesh(scene, in, file, 1.0f, &part)) continue;
    std::vector<Influence> influences(part.positions.size());
    std::vector<int> count(part.positions.size(), 0);
    for (unsigned b = 0; b < in->mNumBones; ++b) {
      const aiBone* bone = in->mBones[b];
      const int joint = joint_named(bone->mName.C_Str());
      KINSIM_THROW_UNLESS(joint >= 0, "bone '", bone->mName.C_Str(), "' names no node");
      KINSIM_THROW_UNLESS(skin.bones.size() < 65535, "more than 65535 bones");
      const Eigen::Affine3d offset = ToEigen(bone->mOffsetMatrix);
      KINSIM_THROW_UNLESS(offset.matrix().allFinite(), "bone '", bone->mName.C_Str(), "' has an offset that is not finite");
      const uint16_t id = static_cast<uint16_t>(skin.bones.size());
      skin.bones.push_back({joint, offset});
      any_bones = true;
      for (unsigned w = 0; w < bone->mNumWeights; ++w) {
        const aiVertexWeight& vw = bone->mWeights[w];
        if (vw.mVertexId >= influences.size() || !(vw.mWeight > 0.f)) continue;
        int& c = count[vw.mVertexId];
        if (c == 4) continue;  // LimitBoneWeights keeps four; be safe
        influences[vw.mVertexId].bone[c] = id;
        influences[vw.mVertexId].weight[c] = vw.mWeight;
        ++c;
      }
    }
    // Vertices no bone moves ride on the node that draws the mesh.
    const int mesh_joint = joint_of_mesh[mi] >= 0 ? joint_of_mesh[mi] : 0;
    int rigid = -1;
    for (size_t v = 0; v < influences.size(); ++v) {
      Influence& inf = influences[v];
      const float sum = inf.weight[0] + inf.weight[1] + inf.weight[2] + inf.weight[3];
      if (count[v] == 0 || !(sum > 1e-6f)) {
        if (rigid < 0) {
          rigid = static_cast<int>(skin.bones.size());
          skin.bones.push_back({mesh_joint, Eigen::Affine3d::Identity()});
        }
        inf = Influence{};
        inf.bone[0] = static_cast<uint16_t>(rigid);
        inf.weight[0] = 1.f;
        continue;
      }
      for (float& w : inf.weight) w /= sum;
    }
    skin.bind_positions.push_back(part.positions);
    skin.bind_normals.push_back(part.normals);
    skin.influences.push_back(std::move(influences));
    skin.vertex_part.push_back(std::vector<uint8_t>(part.positions.size(), static_cast<uint8_t>(std::min<size_t>(bind.parts.size(), 255))));
    skin.part_names.push_back(in->mName.length > 0 ? in->mName.C_Str() : "part" + std::to_string(bind.parts.size()));
    bind.parts.push_back(std::move(part));
  }
  KINSIM_THROW_UNLESS(!bind.parts.empty(), "mesh holds no triangles");
  KINSIM_THROW_UNLESS(any_bones, "the file has no bones (use shape: mesh for a rigid mesh)");
  // The animation: by name, else the first; none keeps the nodes' rest transforms.
  const aiAnimation* anim = nullptr;
  for (unsigned a = 0; a < scene->mNumAnimations; ++a)
    if (animation.empty() || animation == scene->mAnimations[a]->mName.C_Str()) {
      anim = scene->mAnimations[a];
      break;
    }
  if (!animation.empty() && anim == nullptr) {
    std::string names;
    for (unsigned a = 0; a < scene->mNumAnimations; ++a)
      names += std::string(names.empty() ? "" : ", ") + "'" + scene->mAnimations[a]->mName.C_Str() + "'";
    throw InputError("no animation '" + animation + "' in the file (it has: " + (names.empty() ? "none" : names) + ")");
  }
  if (anim != nullptr) {
    const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
    skin.duration_s = anim->mDuration / tps;
    KINSIM_THROW_UNLESS(std::isfinite(skin.duration_s) && skin.duration_s >= 0, "animation duration is not finite");
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      const int joint = joint_named(ch->mNodeName.C_Str());
      if (joint < 0) continue;
      JointTrack& tr = skin.joints[joint].track;
      auto time = [&](double ticks, const std::vector<double>& ts) {
        const double t = ticks / tps;
        // Repeated times are kept (a step): interpolation only divides across increasing ones.
        KINSIM_THROW_UNLESS(std::isfinite(t) && (ts.empty() || t >= ts.back()), "animation channel '",
                            ch->mNodeName.C_Str(), "' has keys out of order");
        return t;
      };
      for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) {
        tr.position_t.push_back(time(ch->mPositionKeys[k].mTime, tr.position_t));
        const aiVector3D& v = ch->mPositionKeys[k].mValue;
        tr.position.emplace_back(v.x, v.y, v.z);
      }
      for (unsigned k = 0; k < ch->mNumRotationKeys; ++k) {
        tr.rotation_t.push_back(time(ch->mRotationKeys[k].mTime, tr.rotation_t));
        const aiQuaternion& q = ch->mRotationKeys[k].mValue;
        tr.rotation.push_back(Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized());
      }
      for (unsigned k = 0; k < ch->mNumScalingKeys; ++k) {
        tr.scale_t.push_back(time(ch->mScalingKeys[k].mTime, tr.scale_t));
        const aiVector3D& v = ch->mScalingKeys[k].mValue;
        tr.scale.emplace_back(v.x, v.y, v.z);
      }
      bool finite = true;
      for (const auto& v : tr.position) finite = finite && v.allFinite();
      for (const auto& q : tr.rotation) finite = finite && q.coeffs().allFinite();
      for (const auto& v : tr.scale) finite = finite && v.allFinite();
      KINSIM_THROW_UNLESS(finite, "animation channel '", ch->mNodeName.C_Str(), "' has keys that are not finite");
    }
  }
  PosedMesh posed;
  PoseSkin(skin, 0.0, &posed);
  *mesh = WithVertices(bind, posed);
  return skin;
}

}  // namespace

}  // namespace kinsim::sim
