// PLY reader and writer (Turk's format, as documented by Paul Bourke): a header of elements and
// typed properties, then ascii or binary data. Only the vertex and face elements are used; others
// are skipped property by property so any file with extra elements still loads.
#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "render/mesh_io.hpp"

namespace procam::render {
namespace {

enum class Encoding { Ascii, BinaryLE, BinaryBE };

struct Property {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // non-empty for lists
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

int typeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// Reads one value of PLY type `t`, converted to double.
class Reader {
 public:
  Reader(std::istream& in, Encoding enc) : in_(in), enc_(enc) {}
  bool read(const std::string& t, double& out) {
    if (enc_ == Encoding::Ascii) return static_cast<bool>(in_ >> out);
    unsigned char b[8];
    const int n = typeSize(t);
    if (!in_.read(reinterpret_cast<char*>(b), n)) return false;
    const bool swap = (enc_ == Encoding::BinaryBE) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(b, b + n);
    if (t == "char" || t == "int8")
      out = static_cast<std::int8_t>(b[0]);
    else if (t == "uchar" || t == "uint8")
      out = b[0];
    else if (t == "short" || t == "int16")
      out = load<std::int16_t>(b);
    else if (t == "ushort" || t == "uint16")
      out = load<std::uint16_t>(b);
    else if (t == "int" || t == "int32")
      out = load<std::int32_t>(b);
    else if (t == "uint" || t == "uint32")
      out = load<std::uint32_t>(b);
    else if (t == "float" || t == "float32")
      out = load<float>(b);
    else
      out = load<double>(b);
    return true;
  }

 private:
  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return v;
  }
  std::istream& in_;
  Encoding enc_;
};

}  // namespace

std::expected<Mesh, std::string> loadPly(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected(file + ": cannot open for reading");
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0)
    return std::unexpected(file + ": first line is '" + line + "', expected 'ply'");
  Encoding enc = Encoding::Ascii;
  std::vector<Element> elements;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    const std::string where = file + ": header line " + std::to_string(line_no);
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii")
        enc = Encoding::Ascii;
      else if (f == "binary_little_endian")
        enc = Encoding::BinaryLE;
      else if (f == "binary_big_endian")
        enc = Encoding::BinaryBE;
      else
        return std::unexpected(where + ": format '" + f +
                               "', expected ascii, binary_little_endian or binary_big_endian");
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (count < 0) return std::unexpected(where + ": element '" + e.name + "' without a count");
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) return std::unexpected(where + ": property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list")
        ls >> p.count_type >> p.type >> p.name;
      else {
        p.type = t;
        ls >> p.name;
      }
      if (typeSize(p.type) == 0 || (!p.count_type.empty() && typeSize(p.count_type) == 0))
        return std::unexpected(where + ": property '" + p.name + "' has unknown type '" + t + "'");
      elements.back().props.push_back(p);
    } else if (word == "end_header") {
      break;
    }
  }
  if (!in) return std::unexpected(file + ": no end_header line");

  Mesh mesh;
  Reader r(in, enc);
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iu = -1, iv = -1, ir = -1, ig = -1,
        ib = -1, iface = -1;
    bool color_is_byte = true;
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const auto& n = e.props[static_cast<std::size_t>(k)].name;
      if (n == "x")
        ix = k;
      else if (n == "y")
        iy = k;
      else if (n == "z")
        iz = k;
      else if (n == "nx")
        inx = k;
      else if (n == "ny")
        iny = k;
      else if (n == "nz")
        inz = k;
      else if (n == "s" || n == "u" || n == "texture_u")
        iu = k;
      else if (n == "t" || n == "v" || n == "texture_v")
        iv = k;
      else if (n == "red" || n == "r")
        ir = k;
      else if (n == "green" || n == "g")
        ig = k;
      else if (n == "blue" || n == "b")
        ib = k;
      else if (n == "vertex_indices" || n == "vertex_index")
        iface = k;
      if (k == ir) color_is_byte = typeSize(e.props[static_cast<std::size_t>(k)].type) == 1;
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0))
      return std::unexpected(file + ": vertex element lacks x, y or z");
    if (is_face && iface < 0)
      return std::unexpected(file + ": face element lacks a vertex_indices list");
    std::vector<double> values(e.props.size());
    for (std::size_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (p.count_type.empty()) {
          if (!r.read(p.type, values[k]))
            return std::unexpected(file + ": " + e.name + " " + std::to_string(i) + " of " +
                                   std::to_string(e.count) + ": data ends early");
          continue;
        }
        double n = 0;
        if (!r.read(p.count_type, n) || n < 0)
          return std::unexpected(file + ": " + e.name + " " + std::to_string(i) +
                                 ": bad list length");
        std::vector<std::uint32_t> list(static_cast<std::size_t>(n));
        for (auto& item : list) {
          double v = 0;
          if (!r.read(p.type, v) || v < 0)
            return std::unexpected(file + ": " + e.name + " " + std::to_string(i) +
                                   ": bad or missing list item (a vertex index >= 0 expected)");
          item = static_cast<std::uint32_t>(v);
        }
        if (is_face && static_cast<int>(k) == iface) {
          // Polygons become a triangle fan (faces from scanners are triangles or convex quads).
          for (std::size_t t = 2; t < list.size(); ++t)
            mesh.indices.insert(mesh.indices.end(), {list[0], list[t - 1], list[t]});
        }
      }
      if (!is_vertex) continue;
      auto f = [&](int k) { return static_cast<float>(values[static_cast<std::size_t>(k)]); };
      mesh.positions.emplace_back(f(ix), f(iy), f(iz));
      if (inx >= 0 && iny >= 0 && inz >= 0) mesh.normals.emplace_back(f(inx), f(iny), f(inz));
      if (iu >= 0 && iv >= 0) mesh.uvs.emplace_back(f(iu), 1.0f - f(iv));  // PLY t grows upwards
      if (ir >= 0 && ig >= 0 && ib >= 0) {
        const float s = color_is_byte ? 1.0f / 255.0f : 1.0f;
        mesh.colors.emplace_back(f(ir) * s, f(ig) * s, f(ib) * s);
      }
    }
  }
  if (mesh.positions.empty()) return std::unexpected(file + ": no vertices");
  if (auto e = checkMesh(mesh, file); !e.empty()) return std::unexpected(e);
  return mesh;
}

std::expected<void, std::string> writePly(const std::filesystem::path& path, const Mesh& mesh) {
  if (auto e = checkMesh(mesh, path.string()); !e.empty()) return std::unexpected(e);
  const bool normals = !mesh.normals.empty(), uvs = !mesh.uvs.empty(),
             colors = !mesh.colors.empty();
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return std::unexpected(tmp.string() + ": cannot open for writing");
    out << "ply\nformat binary_little_endian 1.0\ncomment procam render\n"
        << "element vertex " << mesh.positions.size() << "\n"
        << "property float x\nproperty float y\nproperty float z\n";
    if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
    if (uvs) out << "property float s\nproperty float t\n";
    if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "element face " << mesh.triangleCount() << "\n"
        << "property list uchar uint vertex_indices\nend_header\n";
    static_assert(std::endian::native == std::endian::little,
                  "writer assumes a little-endian host");
    auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      put(mesh.positions[i]);
      if (normals) put(mesh.normals[i]);
      if (uvs) {
        put(mesh.uvs[i].x);
        put(1.0f - mesh.uvs[i].y);
      }
      if (colors)
        for (int c = 0; c < 3; ++c) {
          const float v = std::clamp(mesh.colors[i][c], 0.0f, 1.0f);
          put(static_cast<std::uint8_t>(v * 255.0f + 0.5f));
        }
    }
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      put(std::uint8_t{3});
      for (int k = 0; k < 3; ++k) put(mesh.indices[3 * t + static_cast<std::size_t>(k)]);
    }
    if (!out.flush()) return std::unexpected(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return std::unexpected(path.string() + ": rename failed: " + ec.message());
  return {};
}

}  // namespace procam::render
