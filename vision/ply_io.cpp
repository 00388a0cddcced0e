#include "vision/ply_io.hpp"

#include "vision/atomic_file.hpp"

#include <unistd.h>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace procam::vision {
namespace {

enum class Format { kAscii, kLittle, kBig };

struct Property {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // list only
  bool is_list = false;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

int typeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// Sequential reader over the body, binary or ascii, that refuses to run past the end.
class Body {
 public:
  Body(const std::string& data, std::size_t pos, Format f) : data_(data), pos_(pos), f_(f) {
    if (f_ == Format::kAscii) ascii_.str(data_.substr(pos_));
  }
  bool read(const std::string& type, double& out) {
    if (f_ == Format::kAscii) return static_cast<bool>(ascii_ >> out);
    const int n = typeSize(type);
    if (pos_ + std::size_t(n) > data_.size()) return false;
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, std::size_t(n));
    pos_ += std::size_t(n);
    const bool swap = (f_ == Format::kBig) == (std::endian::native == std::endian::little);
    if (swap)
      for (int i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    if (type == "char" || type == "int8")
      out = static_cast<std::int8_t>(b[0]);
    else if (type == "uchar" || type == "uint8")
      out = b[0];
    else if (type == "short" || type == "int16")
      out = load<std::int16_t>(b);
    else if (type == "ushort" || type == "uint16")
      out = load<std::uint16_t>(b);
    else if (type == "int" || type == "int32")
      out = load<std::int32_t>(b);
    else if (type == "uint" || type == "uint32")
      out = load<std::uint32_t>(b);
    else if (type == "float" || type == "float32")
      out = load<float>(b);
    else
      out = load<double>(b);
    return true;
  }

 private:
  template <class T>
  static double load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return static_cast<double>(v);
  }
  const std::string& data_;
  std::size_t pos_;
  Format f_;
  std::istringstream ascii_;
};

}  // namespace

std::expected<PlyContent, std::string> readPly(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected(where + ": cannot open for reading");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.rfind("ply", 0) != 0)
    return std::unexpected(where + ": not a PLY file (expected the magic word 'ply' first)");
  const auto end = data.find("end_header");
  if (end == std::string::npos) return std::unexpected(where + ": header has no end_header");
  std::size_t body = data.find('\n', end);
  if (body == std::string::npos) return std::unexpected(where + ": nothing after end_header");
  ++body;

  std::istringstream header(data.substr(0, end));
  std::string line;
  Format format = Format::kAscii;
  bool have_format = false;
  std::vector<Element> elements;
  int line_no = 0;
  while (std::getline(header, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    const std::string at = where + ": header line " + std::to_string(line_no) + ": ";
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii")
        format = Format::kAscii;
      else if (f == "binary_little_endian")
        format = Format::kLittle;
      else if (f == "binary_big_endian")
        format = Format::kBig;
      else
        return std::unexpected(at + "format '" + f + "', expected ascii or binary_*_endian");
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long n = -1;
      ls >> e.name >> n;
      if (n < 0) return std::unexpected(at + "element '" + e.name + "' without a valid count");
      e.count = static_cast<std::size_t>(n);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) return std::unexpected(at + "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        p.is_list = true;
        ls >> p.count_type >> p.type >> p.name;
        if (!typeSize(p.count_type) || !typeSize(p.type))
          return std::unexpected(at + "list property '" + p.name + "' with unknown types");
      } else {
        p.type = t;
        ls >> p.name;
        if (!typeSize(p.type))
          return std::unexpected(at + "property '" + p.name + "' of unknown type '" + t + "'");
      }
      elements.back().props.push_back(p);
    }
  }
  if (!have_format) return std::unexpected(where + ": header has no format line");

  PlyContent out;
  Body reader(data, body, format);
  bool have_vertices = false;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ir = -1, ifc = -1;
    for (int k = 0; k < int(e.props.size()); ++k) {
      const auto& n = e.props[std::size_t(k)].name;
      if (n == "x") ix = k;
      if (n == "y") iy = k;
      if (n == "z") iz = k;
      if (n == "nx") inx = k;
      if (n == "ny") iny = k;
      if (n == "nz") inz = k;
      if (n == "reflectance" || n == "intensity") ir = k;
      if ((n == "vertex_indices" || n == "vertex_index") && e.props[std::size_t(k)].is_list)
        ifc = k;
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0)
        return std::unexpected(where + ": element vertex lacks x, y or z");
      have_vertices = true;
      out.cloud.points.reserve(e.count);
    }
    const bool normals = is_vertex && inx >= 0 && iny >= 0 && inz >= 0;
    std::vector<double> values(e.props.size());
    std::vector<int> polygon;
    for (std::size_t i = 0; i < e.count; ++i) {
      polygon.clear();
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.is_list) {
          if (!reader.read(p.type, values[k]))
            return std::unexpected(where + ": file ends inside element " + e.name + " " +
                                   std::to_string(i) + " of " + std::to_string(e.count));
          continue;
        }
        double n = 0;
        if (!reader.read(p.count_type, n) || n < 0)
          return std::unexpected(where + ": bad list length in element " + e.name + " " +
                                 std::to_string(i));
        for (int j = 0; j < int(n); ++j) {
          double v = 0;
          if (!reader.read(p.type, v))
            return std::unexpected(where + ": file ends inside element " + e.name + " " +
                                   std::to_string(i));
          if (int(k) == ifc) polygon.push_back(int(v));
        }
      }
      if (is_vertex) {
        out.cloud.points.emplace_back(float(values[std::size_t(ix)]),
                                      float(values[std::size_t(iy)]),
                                      float(values[std::size_t(iz)]));
        if (normals)
          out.cloud.normals.emplace_back(float(values[std::size_t(inx)]),
                                         float(values[std::size_t(iny)]),
                                         float(values[std::size_t(inz)]));
        if (ir >= 0) out.cloud.reflectance.push_back(float(values[std::size_t(ir)]));
      } else if (is_face) {
        for (std::size_t j = 2; j < polygon.size(); ++j)
          out.faces.emplace_back(polygon[0], polygon[j - 1], polygon[j]);
      }
    }
  }
  if (!have_vertices) return std::unexpected(where + ": no vertex element");
  const auto nv = static_cast<long long>(out.cloud.points.size());
  for (std::size_t f = 0; f < out.faces.size(); ++f)
    for (int j = 0; j < 3; ++j)
      if (out.faces[f][j] < 0 || out.faces[f][j] >= nv)
        return std::unexpected(where + ": face " + std::to_string(f) + " names vertex " +
                               std::to_string(out.faces[f][j]) + ", expected 0.." +
                               std::to_string(nv - 1));
  return out;
}

std::string plyHeader(std::string_view comment, std::size_t vertices,
                      const std::vector<std::string>& vertex_properties,
                      std::optional<std::size_t> triangles) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment ";
  out.append(comment);
  out += "\nelement vertex " + std::to_string(vertices) + "\n";
  for (const auto& p : vertex_properties) out += "property " + p + "\n";
  if (triangles)
    out +=
        "element face " + std::to_string(*triangles) + "\nproperty list uchar int vertex_indices\n";
  return out + "end_header\n";
}

std::expected<void, std::string> writeCloudPly(const std::filesystem::path& path,
                                               const PointCloud& cloud) {
  const bool normals = cloud.hasNormals();
  const bool refl = cloud.hasReflectance();
  std::vector<std::string> properties = {"float x", "float y", "float z"};
  if (normals) properties.insert(properties.end(), {"float nx", "float ny", "float nz"});
  if (refl) properties.push_back("float reflectance");
  std::string out = plyHeader("procam surface model", cloud.points.size(), properties);
  out.reserve(out.size() + cloud.points.size() * 28);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) plyAppend(out, cloud.points[i][k]);
    if (normals)
      for (int k = 0; k < 3; ++k) plyAppend(out, cloud.normals[i][k]);
    if (refl) plyAppend(out, cloud.reflectance[i]);
  }
  return writeBytesAtomically(path, out);
}

std::expected<void, std::string> writeMeshPly(const std::filesystem::path& path,
                                              const TriangleMesh& mesh) {
  const bool refl = mesh.hasReflectance();
  std::vector<std::string> properties = {"float x", "float y", "float z"};
  if (refl) properties.push_back("float reflectance");
  std::string out =
      plyHeader("procam surface model", mesh.vertices.size(), properties, mesh.faces.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) plyAppend(out, mesh.vertices[i][k]);
    if (refl) plyAppend(out, mesh.reflectance[i]);
  }
  for (const auto& f : mesh.faces) {
    plyAppend(out, static_cast<std::uint8_t>(3));
    for (int k = 0; k < 3; ++k) plyAppend(out, static_cast<std::int32_t>(f[k]));
  }
  return writeBytesAtomically(path, out);
}

}  // namespace procam::vision
