// glTF 2.0 JSON: nesting, list lengths, the node hierarchy, and every extent a
// buffer, buffer view or accessor claims, against the bytes that back it and
// the configured maxima, before assimp allocates for any of them.
#include <algorithm>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "format_limits.h"
#include "gltf_node_tree.h"
#include "referenced_files.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The checks of one asset: its file (for messages and its folder) and limits.
struct Asset {
  const fs::path& path;
  const LoadOptions& options;
  fs::path folder;

  Error error(const std::string& what) const {
    return parse_error(path.string() + ": glTF " + what);
  }

  // A non-negative integer member; `fallback` when it is absent and optional.
  Result<std::uint64_t> count(const json& object, const char* key, const std::string& where,
                              const std::uint64_t* fallback = nullptr) const {
    if (!object.contains(key)) {
      if (fallback) return *fallback;
      return error(where + "." + key + " is missing");
    }
    if (!object[key].is_number_unsigned())
      return error(where + "." + key + " is not a non-negative integer");
    return object[key].get<std::uint64_t>();
  }
  Result<std::uint64_t> index(const json& object, const char* key, const std::string& where,
                              std::size_t size) const {
    auto value = count(object, key, where);
    if (value && *value >= size)
      return error(where + "." + key + " = " + std::to_string(*value) + " is not an index below " +
                   std::to_string(size));
    return value;
  }
};

const json& list(const json& doc, const char* key) {
  static const json kEmpty = json::array();
  return doc.contains(key) ? doc[key] : kEmpty;
}

// A first pass over the JSON that only follows its nesting and counts its
// values, and stops at the first level deeper than kMaxJsonDepth (assimp's
// JSON reader recurses once per level), at more values than `max_values`
// (each costs both parsers a node in memory, far more than its bytes), or at
// the first syntax error.
struct ShapeScan : nlohmann::json_sax<json> {
  explicit ShapeScan(std::uint64_t limit) : max_values(limit) {}
  std::uint64_t max_values, values = 0;
  std::size_t depth = 0, error_byte = 0;
  bool too_deep = false;

  bool value() { return ++values <= max_values; }
  bool enter() {
    too_deep = ++depth > kMaxJsonDepth;
    return !too_deep && value();
  }
  bool leave() {
    --depth;
    return true;
  }
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return enter(); }
  bool key(string_t&) override { return true; }
  bool end_object() override { return leave(); }
  bool start_array(std::size_t) override { return enter(); }
  bool end_array() override { return leave(); }
  bool parse_error(std::size_t byte, const std::string&,
                   const nlohmann::detail::exception&) override {
    error_byte = byte;
    return false;
  }
};

Result<json> parse_bounded(const Asset& asset, std::string_view text) {
  while (!text.empty() && (text.back() == '\0' || text.back() == ' '))
    text.remove_suffix(1);  // GLB padding
  const std::uint64_t max_values = kJsonValuesPerSceneObject * asset.options.max_scene_objects;
  ShapeScan scan(max_values);
  if (!json::sax_parse(text.begin(), text.end(), &scan)) {
    if (scan.too_deep)
      return asset.error("JSON is nested deeper than the limit of " +
                         std::to_string(kMaxJsonDepth) + " levels");
    if (scan.values > max_values)
      return asset.error("JSON holds more than the limit of " + std::to_string(max_values) +
                         " values (" + std::to_string(kJsonValuesPerSceneObject) +
                         " per max_scene_objects)");
    return asset.error("JSON is malformed at byte " + std::to_string(scan.error_byte));
  }
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (!doc.is_object()) return asset.error("JSON is not an object");
  return doc;
}

Status check_version_and_lists(const Asset& asset, const json& doc) {
  const json& version =
      doc.contains("asset") && doc["asset"].is_object() && doc["asset"].contains("version")
          ? doc["asset"]["version"]
          : json();
  if (!version.is_string() || version.get<std::string>().rfind("2.", 0) != 0)
    return asset.error(
        "asset.version is " +
        (version.is_string() ? "'" + version.get<std::string>() + "'" : std::string("missing")) +
        "; only glTF 2.0 is read");
  static constexpr std::array<const char*, 13> kLists = {
      "accessors", "animations", "bufferViews", "buffers", "cameras", "images",  "materials",
      "meshes",    "nodes",      "samplers",    "scenes",  "skins",   "textures"};
  for (const char* key : kLists) {
    if (!doc.contains(key)) continue;
    if (!doc[key].is_array()) return asset.error(std::string(key) + " is not a list");
    if (doc[key].size() > asset.options.max_scene_objects)
      return asset.error("has " + std::to_string(doc[key].size()) + " " + key +
                         ", more than the limit of " +
                         std::to_string(asset.options.max_scene_objects));
    for (std::size_t i = 0; i < doc[key].size(); ++i)
      if (!doc[key][i].is_object())
        return asset.error(std::string(key) + "[" + std::to_string(i) + "] is not an object");
  }
  return Ok{};
}

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

// What a data: URI decodes to, at most.
std::uint64_t data_uri_bytes(const std::string& uri) {
  const std::size_t comma = uri.find(',');
  if (comma == std::string::npos) return 0;
  const std::size_t payload = uri.size() - comma - 1;
  if (uri.rfind(";base64", comma) == std::string::npos) return payload;
  return payload / 4 * 3;
}

// The bytes behind each buffer: its BIN chunk, data URI or file.
Result<std::vector<std::uint64_t>> buffer_bytes(const Asset& asset, const json& buffers,
                                                const std::uint64_t* binary_chunk_bytes) {
  std::vector<std::uint64_t> bytes;
  for (std::size_t b = 0; b < buffers.size(); ++b) {
    const std::string where = "buffers[" + std::to_string(b) + "]";
    auto claimed = asset.count(buffers[b], "byteLength", where);
    if (!claimed) return claimed.error();
    std::uint64_t available = 0;
    if (!buffers[b].contains("uri")) {
      if (b != 0 || binary_chunk_bytes == nullptr)
        return asset.error(where + " has no uri and no GLB binary chunk");
      available = *binary_chunk_bytes;
    } else if (!buffers[b]["uri"].is_string()) {
      return asset.error(where + ".uri is not a string");
    } else if (const std::string uri = buffers[b]["uri"]; is_data_uri(uri)) {
      available = data_uri_bytes(uri);
    } else {
      auto file = resolve_uri(asset.folder, uri, asset.options.allow_outside_references);
      if (!file) return asset.error(where + " " + file.error().message);
      std::error_code ec;
      if (!fs::is_regular_file(*file, ec))
        return asset.error(where + " uri '" + uri + "' is no regular file");
      available = fs::file_size(*file, ec);
      if (ec) return asset.error(where + " uri '" + uri + "' cannot be read: " + ec.message());
    }
    if (*claimed > available)
      return asset.error(where + " claims " + std::to_string(*claimed) + " bytes, its data holds " +
                         std::to_string(available));
    bytes.push_back(*claimed);
  }
  return bytes;
}

Status check_image_uris(const Asset& asset, const json& images) {
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (!images[i].contains("uri") || !images[i]["uri"].is_string()) continue;
    const std::string uri = images[i]["uri"];
    if (is_data_uri(uri)) continue;
    if (auto file = resolve_uri(asset.folder, uri, asset.options.allow_outside_references); !file)
      return asset.error("images[" + std::to_string(i) + "] " + file.error().message);
  }
  return Ok{};
}

struct View {
  std::uint64_t length = 0, stride = 0;
};

Result<std::vector<View>> buffer_views(const Asset& asset, const json& views,
                                       const std::vector<std::uint64_t>& buffers) {
  std::vector<View> out;
  constexpr std::uint64_t kZero = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const std::string where = "bufferViews[" + std::to_string(v) + "]";
    auto buffer = asset.index(views[v], "buffer", where, buffers.size());
    auto offset = asset.count(views[v], "byteOffset", where, &kZero);
    auto length = asset.count(views[v], "byteLength", where);
    auto stride = asset.count(views[v], "byteStride", where, &kZero);
    for (const auto* r : {&buffer, &offset, &length, &stride})
      if (!*r) return r->error();
    if (*offset > buffers[*buffer] || *length > buffers[*buffer] - *offset)
      return asset.error(where + " spans bytes " + std::to_string(*offset) + " + " +
                         std::to_string(*length) + ", beyond the " +
                         std::to_string(buffers[*buffer]) + " bytes of buffer " +
                         std::to_string(*buffer));
    out.push_back({*length, *stride});
  }
  return out;
}

Result<std::uint64_t> component_bytes(const Asset& asset, const json& accessor,
                                      const std::string& where) {
  auto type = asset.count(accessor, "componentType", where);
  if (!type) return type.error();
  switch (*type) {
    case 5120:
    case 5121:
      return std::uint64_t{1};
    case 5122:
    case 5123:
      return std::uint64_t{2};
    case 5125:
    case 5126:
      return std::uint64_t{4};
    default:
      return asset.error(where + ".componentType " + std::to_string(*type) + " is unknown");
  }
}

Result<std::uint64_t> components(const Asset& asset, const json& accessor,
                                 const std::string& where) {
  static constexpr std::array<std::pair<const char*, std::uint64_t>, 7> kTypes = {{{"SCALAR", 1},
                                                                                   {"VEC2", 2},
                                                                                   {"VEC3", 3},
                                                                                   {"VEC4", 4},
                                                                                   {"MAT2", 4},
                                                                                   {"MAT3", 9},
                                                                                   {"MAT4", 16}}};
  if (accessor.contains("type") && accessor["type"].is_string())
    for (const auto& [name, n] : kTypes)
      if (accessor["type"] == name) return n;
  return asset.error(where + ".type is missing or unknown");
}

// `count` elements of `element` bytes every `stride` (0: packed) from
// `offset` must lie inside `view`.
Status check_span(const Asset& asset, const std::string& where, const View& view,
                  std::uint64_t offset, std::uint64_t count, std::uint64_t element,
                  std::uint64_t stride) {
  if (stride == 0) stride = element;
  const bool fits = count == 0 || (offset <= view.length && element <= view.length - offset &&
                                   count - 1 <= (view.length - offset - element) / stride);
  if (fits) return Ok{};
  return asset.error(where + " claims " + std::to_string(count) + " elements of " +
                     std::to_string(element) + " bytes, more than its buffer view's " +
                     std::to_string(view.length) + " bytes hold");
}

Status check_sparse(const Asset& asset, const json& sparse, const std::string& where,
                    const std::vector<View>& views, std::uint64_t count, std::uint64_t element) {
  constexpr std::uint64_t kZero = 0;
  auto entries = asset.count(sparse, "count", where);
  if (!entries) return entries.error();
  if (*entries > count) return asset.error(where + ".count exceeds the accessor's count");
  for (const char* part : {"indices", "values"}) {
    const std::string at = where + "." + part;
    if (!sparse.contains(part) || !sparse[part].is_object()) return asset.error(at + " is missing");
    auto view = asset.index(sparse[part], "bufferView", at, views.size());
    auto offset = asset.count(sparse[part], "byteOffset", at, &kZero);
    if (!view) return view.error();
    if (!offset) return offset.error();
    std::uint64_t size = element;
    if (std::string(part) == "indices") {
      auto index_bytes = component_bytes(asset, sparse[part], at);
      if (!index_bytes) return index_bytes.error();
      size = *index_bytes;
    }
    if (auto status = check_span(asset, at, views[*view], *offset, *entries, size, 0); !status)
      return status;
  }
  return Ok{};
}

Result<std::vector<std::uint64_t>> accessor_counts(const Asset& asset, const json& accessors,
                                                   const std::vector<View>& views) {
  std::vector<std::uint64_t> counts;
  constexpr std::uint64_t kZero = 0;
  for (std::size_t a = 0; a < accessors.size(); ++a) {
    const json& accessor = accessors[a];
    const std::string where = "accessors[" + std::to_string(a) + "]";
    auto count = asset.count(accessor, "count", where);
    auto size = component_bytes(asset, accessor, where);
    auto n = components(asset, accessor, where);
    auto offset = asset.count(accessor, "byteOffset", where, &kZero);
    for (const auto* r : {&count, &size, &n, &offset})
      if (!*r) return r->error();
    if (accessor.contains("bufferView")) {
      auto view = asset.index(accessor, "bufferView", where, views.size());
      if (!view) return view.error();
      const View& v = views[*view];
      if (auto status = check_span(asset, where, v, *offset, *count, *size * *n, v.stride); !status)
        return status.error();
    } else if (*count > asset.options.max_vertices) {
      // No view: zeros that assimp allocates all the same.
      return asset.error(where + " claims " + std::to_string(*count) +
                         " elements without a buffer view, more than the limit of " +
                         std::to_string(asset.options.max_vertices));
    }
    if (accessor.contains("sparse"))
      if (auto status =
              check_sparse(asset, accessor["sparse"], where + ".sparse", views, *count, *size * *n);
          !status)
        return status.error();
    counts.push_back(*count);
  }
  return counts;
}

struct MeshSize {
  std::uint64_t vertices = 0, triangles = 0;
};

Result<std::vector<MeshSize>> mesh_sizes(const Asset& asset, const json& meshes,
                                         const std::vector<std::uint64_t>& accessors) {
  std::vector<MeshSize> out;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const std::string where = "meshes[" + std::to_string(m) + "].primitives";
    const json& primitives = list(meshes[m], "primitives");
    if (!primitives.is_array() || primitives.size() > asset.options.max_scene_objects)
      return asset.error(where + " is not a list of at most " +
                         std::to_string(asset.options.max_scene_objects));
    MeshSize size;
    for (std::size_t p = 0; p < primitives.size(); ++p) {
      const std::string at = where + "[" + std::to_string(p) + "]";
      if (!primitives[p].is_object() || !primitives[p].contains("attributes") ||
          !primitives[p]["attributes"].is_object())
        return asset.error(at + ".attributes is missing");
      // Draco's stream declares its own counts, which only decoding reveals.
      if (primitives[p].contains("extensions") && primitives[p]["extensions"].is_object() &&
          primitives[p]["extensions"].contains("KHR_draco_mesh_compression"))
        return asset.error(at +
                           " is Draco-compressed (KHR_draco_mesh_compression): not read, its "
                           "decoded size cannot be checked before decoding");
      std::uint64_t vertices = 0;
      if (primitives[p]["attributes"].contains("POSITION")) {
        auto position = asset.index(primitives[p]["attributes"], "POSITION", at + ".attributes",
                                    accessors.size());
        if (!position) return position.error();
        vertices = accessors[*position];
      }
      std::uint64_t corners = vertices;
      if (primitives[p].contains("indices")) {
        auto indices = asset.index(primitives[p], "indices", at, accessors.size());
        if (!indices) return indices.error();
        corners = accessors[*indices];
      }
      size.vertices += vertices;
      size.triangles += corners / 3;
    }
    out.push_back(size);
  }
  return out;
}

// The totals assimp allocates: every mesh once as read, and every node's mesh
// again when node transforms are baked in.
Status check_totals(const Asset& asset, const json& nodes, const std::vector<MeshSize>& meshes) {
  MeshSize read, placed;
  for (const MeshSize& m : meshes) {
    read.vertices += m.vertices;
    read.triangles += m.triangles;
  }
  for (const json& node : nodes)
    if (node.contains("mesh")) {
      const MeshSize& m = meshes[std::size_t(node["mesh"].get<std::uint64_t>())];
      placed.vertices += m.vertices;
      placed.triangles += m.triangles;
    }
  const std::uint64_t vertices = std::max(read.vertices, placed.vertices);
  const std::uint64_t triangles = std::max(read.triangles, placed.triangles);
  if (vertices > asset.options.max_vertices)
    return asset.error("meshes hold " + std::to_string(vertices) +
                       " vertices, more than the limit of " +
                       std::to_string(asset.options.max_vertices));
  if (triangles > asset.options.max_triangles)
    return asset.error("meshes hold " + std::to_string(triangles) +
                       " triangles, more than the limit of " +
                       std::to_string(asset.options.max_triangles));
  return Ok{};
}

}  // namespace

Status check_gltf_json(const fs::path& path, std::string_view text,
                       const std::uint64_t* binary_chunk_bytes, const LoadOptions& options) {
  auto folder = mesh_folder(path);
  if (!folder) return folder.error();
  const Asset asset{path, options, *folder};
  auto doc = parse_bounded(asset, text);
  if (!doc) return doc.error();
  if (auto status = check_version_and_lists(asset, *doc); !status) return status;
  const json& nodes = list(*doc, "nodes");
  const json& meshes = list(*doc, "meshes");
  if (auto status = check_gltf_node_tree(path, nodes, list(*doc, "scenes"), meshes.size(), options);
      !status)
    return status;
  auto buffers = buffer_bytes(asset, list(*doc, "buffers"), binary_chunk_bytes);
  if (!buffers) return buffers.error();
  if (auto status = check_image_uris(asset, list(*doc, "images")); !status) return status;
  auto views = buffer_views(asset, list(*doc, "bufferViews"), *buffers);
  if (!views) return views.error();
  auto counts = accessor_counts(asset, list(*doc, "accessors"), *views);
  if (!counts) return counts.error();
  auto sizes = mesh_sizes(asset, meshes, *counts);
  if (!sizes) return sizes.error();
  return check_totals(asset, nodes, *sizes);
}

}  // namespace lungstream::mesh
