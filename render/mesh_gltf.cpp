// glTF 2.0 scenes (.gltf with its buffers and images, or binary .glb) through tinygltf: the default
// scene's node tree with each node's matrix or translation-rotation-scale, triangle primitives
// (lists, strips, fans), POSITION / NORMAL / TEXCOORD_0 / COLOR_0 and the metallic-roughness
// material's base colour (factor x vertex colour x texture). The renderer's Mesh has one texture,
// so every base-colour texture is placed side by side in one atlas (with a white block for
// untextured primitives) and texture coordinates are remapped into it; coordinates are clamped to
// [0, 1] (REPEAT wrapping is not supported). Positions stay in the file's units (glTF: metres).
#include <algorithm>
#include <cstring>
#include <functional>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <opencv2/imgproc.hpp>

#include "render/mesh_io.hpp"
#include "vision/image_file.hpp"
#include "vision/input_file.hpp"
#include "vision/input_limits.hpp"
#include "vision/nesting_depth.hpp"

namespace procam::render {
namespace {

using Result = std::expected<std::vector<float>, std::string>;

// Accessor `index` as `components` floats per element (normalised integers scaled as glTF says).
Result readFloats(const tinygltf::Model& model, int index, int components,
                  const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size()))
    return std::unexpected(what + ": accessor " + std::to_string(index) +
                           " does not exist: expected one of the file's accessors");
  const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
  if (a.sparse.isSparse)
    return std::unexpected(what + ": sparse accessor " + std::to_string(index) +
                           ", expected a plain one");
  const int have = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  if (have < components || have > 4)
    return std::unexpected(what + ": accessor " + std::to_string(index) + " has " +
                           std::to_string(have) + " components, expected " +
                           std::to_string(components));
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
    return std::unexpected(what + ": accessor " + std::to_string(index) +
                           " has no buffer view: expected one of the file's");
  const tinygltf::BufferView& bv = model.bufferViews[static_cast<std::size_t>(a.bufferView)];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()))
    return std::unexpected(what + ": buffer view " + std::to_string(a.bufferView) +
                           " names no buffer: expected one of the file's");
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(bv.buffer)].data;
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  const int stride = a.ByteStride(bv);
  if (size <= 0 || stride <= 0)
    return std::unexpected(what + ": accessor " + std::to_string(index) + " component type " +
                           std::to_string(a.componentType) + ", expected a glTF scalar type");
  // In that order, so no sum can wrap: the offsets, then the last element, inside the buffer.
  const std::size_t element = std::size_t(have) * std::size_t(size);
  const bool offsets_fit =
      bv.byteOffset <= data.size() && a.byteOffset <= data.size() - bv.byteOffset;
  const std::size_t base = offsets_fit ? bv.byteOffset + a.byteOffset : 0;
  if (!offsets_fit ||
      (a.count > 0 && (data.size() - base < element ||
                       a.count - 1 > (data.size() - base - element) / std::size_t(stride))))
    return std::unexpected(what + ": accessor " + std::to_string(index) + " (" +
                           std::to_string(a.count) + " elements) runs past the end of buffer " +
                           std::to_string(bv.buffer) + ": expected an accessor inside its buffer");
  std::vector<float> out;
  out.reserve(a.count * static_cast<std::size_t>(components));
  for (std::size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = data.data() + base + i * static_cast<std::size_t>(stride);
    for (int c = 0; c < components; ++c, p += size) {
      float v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&v, p, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = a.normalized ? *p / 255.0f : *p;
          break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
          const auto s = static_cast<std::int8_t>(*p);
          v = a.normalized ? std::max(s / 127.0f, -1.0f) : s;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t s;
          std::memcpy(&s, p, 2);
          v = a.normalized ? s / 65535.0f : s;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          std::int16_t s;
          std::memcpy(&s, p, 2);
          v = a.normalized ? std::max(s / 32767.0f, -1.0f) : s;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          std::uint32_t s;
          std::memcpy(&s, p, 4);
          v = static_cast<float>(s);
          break;
        }
        default:
          return std::unexpected(what + ": accessor " + std::to_string(index) + " component type " +
                                 std::to_string(a.componentType) +
                                 ", expected float or an integer type");
      }
      out.push_back(v);
    }
  }
  return out;
}

// Indices (unsigned byte, short or int) as exact integers.
std::expected<std::vector<std::uint32_t>, std::string> readIndices(const tinygltf::Model& model,
                                                                   int index,
                                                                   const std::string& what) {
  // glTF 2.0 allows no other index types. A float or signed index, or a normalized one, would
  // reach the conversion to unsigned below as NaN, negative or fractional (undefined behaviour
  // for NaN and out-of-range values; found by fuzz_gltf).
  if (index >= 0 && index < static_cast<int>(model.accessors.size())) {
    const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
    const bool unsigned_type = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                               a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                               a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    if (!unsigned_type || a.normalized)
      return std::unexpected(what + ": accessor " + std::to_string(index) + " component type " +
                             std::to_string(a.componentType) + (a.normalized ? " normalized" : "") +
                             ", expected unsigned byte, short or int indices, not normalized");
  }
  if (index >= 0 && index < static_cast<int>(model.accessors.size()) &&
      model.accessors[static_cast<std::size_t>(index)].componentType ==
          TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    // Through float would lose indices above 2^24: read the words directly.
    const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
    auto checked = readFloats(model, index, 1, what);  // bounds and layout checks
    if (!checked) return std::unexpected(checked.error());
    const tinygltf::BufferView& bv = model.bufferViews[static_cast<std::size_t>(a.bufferView)];
    const auto& data = model.buffers[static_cast<std::size_t>(bv.buffer)].data;
    const int stride = a.ByteStride(bv);
    std::vector<std::uint32_t> out(a.count);
    for (std::size_t i = 0; i < a.count; ++i)
      std::memcpy(&out[i], data.data() + bv.byteOffset + a.byteOffset + i * std::size_t(stride), 4);
    return out;
  }
  auto f = readFloats(model, index, 1, what);
  if (!f) return std::unexpected(f.error());
  std::vector<std::uint32_t> out;
  out.reserve(f->size());
  for (float v : *f) out.push_back(static_cast<std::uint32_t>(v));
  return out;
}

glm::dmat4 nodeMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());  // column-major, as glm
  glm::dmat4 m(1.0);
  if (n.translation.size() == 3)
    m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)  // glTF order x, y, z, w
    m *= glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

// 8-bit BGR of a decoded glTF image (tinygltf gives RGBA or fewer channels, 8 or 16 bits).
std::expected<cv::Mat, std::string> imageToBgr(const tinygltf::Image& im, const std::string& what) {
  const int ch = im.component, bits = im.bits;
  if (auto problem = vision::imageSizeProblem(what + ": image '" + im.name + im.uri + "'", im.width,
                                              im.height);
      !problem.empty())
    return std::unexpected(problem);
  if (im.width <= 0 || im.height <= 0 || ch < 1 || ch > 4 || (bits != 8 && bits != 16) ||
      im.image.size() < std::size_t(im.width) * std::size_t(im.height) * std::size_t(ch * bits / 8))
    return std::unexpected(what + ": image '" + im.name + im.uri + "' could not be decoded (" +
                           std::to_string(im.width) + "x" + std::to_string(im.height) + ", " +
                           std::to_string(ch) + " channels of " + std::to_string(bits) +
                           " bits), expected an 8- or 16-bit image");
  cv::Mat raw(im.height, im.width, CV_MAKETYPE(bits == 8 ? CV_8U : CV_16U, ch),
              const_cast<unsigned char*>(im.image.data()));
  cv::Mat eight;
  raw.convertTo(eight, CV_8U, bits == 8 ? 1.0 : 1.0 / 257.0);
  static const int codes[] = {cv::COLOR_GRAY2BGR, -1, cv::COLOR_RGB2BGR, cv::COLOR_RGBA2BGR};
  cv::Mat bgr;
  if (ch == 2) {  // grey + alpha: the grey channel
    cv::Mat g;
    cv::extractChannel(eight, g, 0);
    cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
  } else {
    cv::cvtColor(eight, bgr, codes[ch - 1]);
  }
  return bgr;
}

struct Primitive {
  Mesh mesh;    // positions, normals, uvs (texture's own), colours
  int texture;  // image index, -1 for none
};

std::expected<Primitive, std::string> loadPrimitive(const tinygltf::Model& model,
                                                    const tinygltf::Primitive& prim,
                                                    const glm::dmat4& world,
                                                    const std::string& what) {
  Primitive out{{}, -1};
  Mesh& m = out.mesh;
  auto attr = [&](const char* name) {
    auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  const int ip = attr("POSITION");
  if (ip < 0) return std::unexpected(what + ": no POSITION attribute, expected one");
  auto pos = readFloats(model, ip, 3, what + " POSITION");
  if (!pos) return std::unexpected(pos.error());
  const std::size_t n = pos->size() / 3;
  const glm::dmat3 normal_matrix = glm::inverseTranspose(glm::dmat3(world));
  for (std::size_t i = 0; i < n; ++i)
    m.positions.emplace_back(
        glm::dvec3(world * glm::dvec4((*pos)[3 * i], (*pos)[3 * i + 1], (*pos)[3 * i + 2], 1.0)));
  if (const int in = attr("NORMAL"); in >= 0) {
    auto nor = readFloats(model, in, 3, what + " NORMAL");
    if (!nor) return std::unexpected(nor.error());
    if (nor->size() != pos->size())
      return std::unexpected(what + ": NORMAL has " + std::to_string(nor->size() / 3) +
                             " entries, expected " + std::to_string(n) + " (one per position)");
    for (std::size_t i = 0; i < n; ++i)
      m.normals.emplace_back(glm::normalize(
          normal_matrix * glm::dvec3((*nor)[3 * i], (*nor)[3 * i + 1], (*nor)[3 * i + 2])));
  }

  glm::dvec4 factor(1.0);
  if (prim.material >= 0 && prim.material < static_cast<int>(model.materials.size())) {
    const auto& pbr = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4)
      factor = {pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2],
                pbr.baseColorFactor[3]};
    const int ti = pbr.baseColorTexture.index;
    if (ti >= 0) {
      if (ti >= static_cast<int>(model.textures.size()) ||
          model.textures[static_cast<std::size_t>(ti)].source < 0 ||
          model.textures[static_cast<std::size_t>(ti)].source >=
              static_cast<int>(model.images.size()))
        return std::unexpected(what + ": base colour texture " + std::to_string(ti) +
                               " names no image");
      if (pbr.baseColorTexture.texCoord != 0)
        return std::unexpected(what + ": base colour texture uses TEXCOORD_" +
                               std::to_string(pbr.baseColorTexture.texCoord) +
                               ", expected TEXCOORD_0");
      out.texture = model.textures[static_cast<std::size_t>(ti)].source;
    }
  }
  if (out.texture >= 0) {
    const int it = attr("TEXCOORD_0");
    if (it < 0)
      return std::unexpected(what + ": textured material without TEXCOORD_0, expected one");
    auto uv = readFloats(model, it, 2, what + " TEXCOORD_0");
    if (!uv) return std::unexpected(uv.error());
    if (uv->size() / 2 != n)
      return std::unexpected(what + ": TEXCOORD_0 has " + std::to_string(uv->size() / 2) +
                             " entries, expected " + std::to_string(n));
    for (std::size_t i = 0; i < n; ++i)  // glTF's (0, 0) is the image's top-left, as ours
      m.uvs.emplace_back(std::clamp((*uv)[2 * i], 0.0f, 1.0f),
                         std::clamp((*uv)[2 * i + 1], 0.0f, 1.0f));
  }
  std::vector<float> colors;
  if (const int ic = attr("COLOR_0"); ic >= 0) {
    auto c = readFloats(model, ic, 3, what + " COLOR_0");
    if (!c) return std::unexpected(c.error());
    const int comps = tinygltf::GetNumComponentsInType(
        static_cast<std::uint32_t>(model.accessors[static_cast<std::size_t>(ic)].type));
    if (comps != 3 && comps != 4)
      return std::unexpected(what + ": COLOR_0 with " + std::to_string(comps) +
                             " components, expected VEC3 or VEC4");
    if (c->size() / 3 != n)
      return std::unexpected(what + ": COLOR_0 has " + std::to_string(c->size() / 3) +
                             " entries, expected " + std::to_string(n));
    colors = std::move(*c);
  }
  for (std::size_t i = 0; i < n; ++i) {
    glm::vec3 c(factor);
    if (!colors.empty()) c *= glm::vec3(colors[3 * i], colors[3 * i + 1], colors[3 * i + 2]);
    m.colors.push_back(c);
  }

  std::vector<std::uint32_t> idx;
  if (prim.indices >= 0) {
    auto r = readIndices(model, prim.indices, what + " indices");
    if (!r) return std::unexpected(r.error());
    idx = std::move(*r);
  } else {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  }
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    m.indices.assign(idx.begin(), idx.end() - static_cast<long>(idx.size() % 3));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 2; i < idx.size(); ++i)  // every other triangle flipped back
      if (i % 2 == 0)
        m.indices.insert(m.indices.end(), {idx[i - 2], idx[i - 1], idx[i]});
      else
        m.indices.insert(m.indices.end(), {idx[i - 1], idx[i - 2], idx[i]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (std::size_t i = 2; i < idx.size(); ++i)
      m.indices.insert(m.indices.end(), {idx[0], idx[i - 1], idx[i]});
  }  // points and lines carry no surface: nothing to draw
  if (auto e = checkMesh(m, what); !e.empty()) return std::unexpected(e);
  if (m.normals.empty()) computeNormals(m);
  return out;
}

// The JSON chunk of a .glb (12-byte header, then chunk length, type "JSON" and the text), or
// nothing when the container is malformed: tinygltf reports that.
std::string_view glbJson(const std::string& bytes) {
  if (bytes.size() < 20 || bytes.compare(16, 4, "JSON") != 0) return {};
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return std::string_view(bytes).substr(20, length);
}

// External buffers and images go through procam's reader, as the file itself did; the first
// refusal is kept to be reported as it is.
struct BufferReads {
  std::string failure;
};

bool readBuffer(std::vector<unsigned char>* out, std::string* err, const std::string& file,
                void* user) {
  auto bytes = vision::readInputFile(file, vision::InputKind::kMesh);
  if (!bytes) {
    auto* reads = static_cast<BufferReads*>(user);
    if (reads->failure.empty()) reads->failure = bytes.error();
    if (err) *err += bytes.error() + "\n";
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

// Paths stay as written: no expansion of '~' or variables in a file's URIs.
std::string sameFilePath(const std::string& file, void*) {
  return file;
}

bool refuseWrite(std::string* err, const std::string& file, const std::vector<unsigned char>&,
                 void*) {
  if (err) *err += file + ": not written (meshes are only read)\n";
  return false;
}

}  // namespace

std::expected<Mesh, std::string> loadGltf(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  auto bytes =
      vision::readInputFile(path, vision::InputKind::kMesh,
                            "a glTF file (.gltf or .glb) of at most " +
                                vision::byteSize(vision::maxBytes(vision::InputKind::kMesh)));
  if (!bytes) return std::unexpected(bytes.error());
  const std::string_view json = ext == ".glb" ? glbJson(*bytes) : std::string_view(*bytes);
  if (const auto scan =
          vision::scanNesting(json, vision::NestedSyntax::kStrictJson, vision::kMaxNestingDepth);
      scan.tooDeep())
    return std::unexpected(
        file + (ext == ".glb" ? "" : ":" + std::to_string(scan.line)) + ": nesting: more than " +
        std::to_string(vision::kMaxNestingDepth) + " levels deep: expected at most " +
        std::to_string(vision::kMaxNestingDepth) + " levels of JSON objects and arrays");
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  BufferReads reads;
  loader.SetFsCallbacks({&tinygltf::FileExists, &sameFilePath, &readBuffer, &refuseWrite, &reads});
  std::string err, warn;
  const std::string base_dir = path.parent_path().empty() ? "." : path.parent_path().string();
  const auto* data = reinterpret_cast<const unsigned char*>(bytes->data());
  const auto size = static_cast<unsigned int>(bytes->size());
  const bool ok =
      ext == ".glb"
          ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, base_dir)
          : loader.LoadASCIIFromString(&model, &err, &warn, bytes->data(), size, base_dir);
  if (!ok) {
    if (!reads.failure.empty())
      return std::unexpected(file + ": a buffer or image it names: " + reads.failure);
    const std::string first = err.substr(0, err.find('\n'));
    return std::unexpected(file + ": not readable as glTF 2.0" +
                           (first.empty() ? std::string() : " (tinygltf: " + first + ")") +
                           ": expected a .gltf or .glb file");
  }

  std::vector<Primitive> prims;
  std::string failure;
  std::function<void(int, const glm::dmat4&, int)> visit = [&](int node, const glm::dmat4& parent,
                                                               int depth) {
    if (!failure.empty()) return;
    if (node < 0 || node >= static_cast<int>(model.nodes.size()) || depth > 64) {
      failure = file + ": node " + std::to_string(node) +
                (depth > 64 ? " nested over 64 deep (a cycle?)" : " does not exist");
      return;
    }
    const tinygltf::Node& n = model.nodes[static_cast<std::size_t>(node)];
    const glm::dmat4 world = parent * nodeMatrix(n);
    if (n.mesh >= 0) {
      if (n.mesh >= static_cast<int>(model.meshes.size())) {
        failure = file + ": node " + std::to_string(node) + " names mesh " +
                  std::to_string(n.mesh) + ", which does not exist";
        return;
      }
      const auto& gm = model.meshes[static_cast<std::size_t>(n.mesh)];
      for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
        auto pr = loadPrimitive(model, gm.primitives[p], world,
                                file + ": mesh " + std::to_string(n.mesh) + " ('" + gm.name +
                                    "') primitive " + std::to_string(p));
        if (!pr) {
          failure = pr.error();
          return;
        }
        prims.push_back(std::move(*pr));
      }
    }
    for (int c : n.children) visit(c, world, depth + 1);
  };
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size())
                      ? model.defaultScene
                      : 0;
    roots = model.scenes[static_cast<std::size_t>(s)].nodes;
  } else {  // no scene: every node that is nobody's child
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && c < static_cast<int>(child.size())) child[static_cast<std::size_t>(c)] = true;
    for (std::size_t i = 0; i < child.size(); ++i)
      if (!child[i]) roots.push_back(static_cast<int>(i));
  }
  for (int r : roots) visit(r, glm::dmat4(1.0), 0);
  if (!failure.empty()) return std::unexpected(failure);

  // One atlas: the used images side by side, then a white block for untextured primitives.
  std::vector<int> used;
  for (const auto& p : prims)
    if (p.texture >= 0 && std::find(used.begin(), used.end(), p.texture) == used.end())
      used.push_back(p.texture);
  std::vector<cv::Mat> images;
  int atlas_w = 0, atlas_h = 0;
  for (int i : used) {
    auto bgr = imageToBgr(model.images[static_cast<std::size_t>(i)],
                          file + ": image " + std::to_string(i));
    if (!bgr) return std::unexpected(bgr.error());
    atlas_w += bgr->cols;
    atlas_h = std::max(atlas_h, bgr->rows);
    images.push_back(std::move(*bgr));
  }
  const bool need_white = !used.empty() && std::any_of(prims.begin(), prims.end(),
                                                       [](auto& p) { return p.texture < 0; });
  constexpr int kWhite = 4;  // wide enough that bilinear filtering at its centre sees only white
  Mesh mesh;
  cv::Mat atlas;
  std::vector<int> x0(used.size(), 0);
  if (!used.empty()) {
    atlas = cv::Mat(atlas_h, atlas_w + (need_white ? kWhite : 0), CV_8UC3, cv::Scalar::all(255));
    int x = 0;
    for (std::size_t k = 0; k < images.size(); ++k) {
      images[k].copyTo(atlas(cv::Rect(x, 0, images[k].cols, images[k].rows)));
      x0[k] = x;
      x += images[k].cols;
    }
  }
  for (auto& p : prims) {
    if (!used.empty()) {
      const float W = static_cast<float>(atlas.cols), H = static_cast<float>(atlas.rows);
      if (p.texture < 0) {
        p.mesh.uvs.assign(p.mesh.positions.size(),
                          glm::vec2((static_cast<float>(atlas_w) + kWhite / 2.0f) / W, 0.5f / H));
      } else {
        const auto k =
            static_cast<std::size_t>(std::find(used.begin(), used.end(), p.texture) - used.begin());
        const float w = static_cast<float>(images[k].cols), h = static_cast<float>(images[k].rows);
        // Texel centres stay texel centres: u in [0, 1] spans [x0, x0 + w] of the atlas.
        for (auto& uv : p.mesh.uvs) uv = {(static_cast<float>(x0[k]) + uv.x * w) / W, uv.y * h / H};
      }
    }
    appendMesh(mesh, p.mesh);
  }
  mesh.texture = atlas;
  if (mesh.indices.empty())
    return std::unexpected(file + ": no triangles in the default scene, expected a mesh");
  if (auto e = checkMesh(mesh, file); !e.empty()) return std::unexpected(e);
  return mesh;
}

}  // namespace procam::render
