#include "vision/ply_io.hpp"

#include "vision/atomic_file.hpp"
#include "vision/input_file.hpp"

#include <unistd.h>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <system_error>

namespace procam::vision {
namespace {

// Faces index vertices with 32-bit signed integers (cv::Vec3i), so neither a vertex count nor a
// list length may reach 2^31.
constexpr std::int64_t kMaxPlyVertices = 2147483647;
constexpr double kMaxPlyListLength = 2147483648.0;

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
  int line = 0;  // of the header, for messages
};

bool isIntegerType(const std::string& t) {
  return t != "float" && t != "float32" && t != "double" && t != "float64";
}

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

std::string endsInside(const std::string& where, const Element& e, std::size_t i) {
  return where + ": file ends inside element " + e.name + " " + std::to_string(i) + " of " +
         std::to_string(e.count) + ": expected the elements its header counts";
}

// A value read from the body as the file wrote it: whole numbers without a fraction.
std::string wholeOrNot(double v) {
  char text[40];
  std::snprintf(text, sizeof text, v == std::floor(v) && std::abs(v) < 1e18 ? "%.0f" : "%g", v);
  return text;
}

std::expected<std::size_t, std::string> checkCounts(const std::vector<Element>& elements,
                                                    Format format, std::size_t body_bytes,
                                                    const std::string& where) {
  // The fewest bytes each element can take (an empty list is its count alone; an ASCII value is
  // a digit and a separator, the last separator optional), so a count the file cannot hold is
  // refused before anything is reserved for it.
  std::uintmax_t need = 0;
  const std::uintmax_t have = body_bytes + (format == Format::kAscii ? 1 : 0);
  for (const Element& e : elements) {
    std::uintmax_t each = 0;
    for (const Property& p : e.props)
      each += format == Format::kAscii
                  ? 2
                  : std::uintmax_t(typeSize(p.is_list ? p.count_type : p.type));
    each = std::max<std::uintmax_t>(each, 1);  // no properties: still a loop to bound
    const std::string at = where + ": header line " + std::to_string(e.line) + ": element " +
                           e.name + " " + std::to_string(e.count);
    if (e.name == "vertex" && e.count > std::size_t(kMaxPlyVertices))
      return std::unexpected(at + ": expected at most " + std::to_string(kMaxPlyVertices) +
                             " vertices (faces index them with 32-bit integers)");
    if (e.count > (have - std::min(have, need)) / each)
      return std::unexpected(at + ": needs at least " + std::to_string(each) +
                             " bytes each, the file has " + std::to_string(body_bytes) +
                             " after its header in all: expected a count the file holds");
    need += e.count * each;
  }
  return need;
}

}  // namespace

std::expected<PlyContent, std::string> readPly(const std::filesystem::path& path) {
  const std::string where = path.string();
  auto read = readInputFile(path, InputKind::kMesh,
                            "a PLY file of at most " + byteSize(maxBytes(InputKind::kMesh)));
  if (!read) return std::unexpected(read.error());
  const std::string& data = *read;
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
      e.line = line_no;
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
        if (!isIntegerType(p.count_type))
          return std::unexpected(at + "list property '" + p.name + "' counted by '" + p.count_type +
                                 "': expected an integer count type");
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
  if (auto counts = checkCounts(elements, format, data.size() - body, where); !counts)
    return std::unexpected(counts.error());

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
          if (!reader.read(p.type, values[k])) return std::unexpected(endsInside(where, e, i));
          continue;
        }
        double n = 0;
        if (!reader.read(p.count_type, n)) return std::unexpected(endsInside(where, e, i));
        // Counts at or past 2^31 would wrap in the loop below; any the rest of the file cannot
        // hold fail there, one read at a time.
        if (!(n >= 0 && n < kMaxPlyListLength && n == std::floor(n)))
          return std::unexpected(where + ": element " + e.name + " " + std::to_string(i) +
                                 ": list length " + wholeOrNot(n) +
                                 ": expected a whole number below 2^31");
        for (long j = 0; j < long(n); ++j) {
          double v = 0;
          if (!reader.read(p.type, v)) return std::unexpected(endsInside(where, e, i));
          if (int(k) != ifc) continue;
          if (!(v >= 0 && v < double(kMaxPlyVertices) + 1))
            return std::unexpected(where + ": face " + std::to_string(i) + " names vertex " +
                                   wholeOrNot(v) + ": expected an index from 0 to " +
                                   std::to_string(kMaxPlyVertices - 1));
          polygon.push_back(int(v));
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
