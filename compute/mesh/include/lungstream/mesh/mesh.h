// Lung surface meshes: the mesh type, loading (assimp) and cleaning (welding
// with meshoptimizer, degenerate and duplicate removal, orientation), topology
// and volume, writing, and the built-in procedural pair of lungs.
//
// Coordinates inside the project are millimetres in the DICOM patient frame
// (LPS: +x patient left, +y posterior, +z superior). Triangles are wound
// counter-clockwise seen from outside, so a closed mesh has positive volume.
//
// Contract: functions that read files or take user input never throw for bad
// input; they return an Error whose message is one line naming the input and
// what is wrong with it (Code::io when a file cannot be read or written,
// Code::parse when its content is unusable, Code::invalid_argument for a bad
// parameter). They are safe to use on untrusted files: sizes are checked
// against LoadOptions before anything is allocated for them. Outputs are owned
// std::vectors; nothing is cached between calls; no function keeps a pointer
// to its arguments.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::mesh {

// A triangle mesh, the form the deformer, the codec and the server share.
struct Mesh {
  std::vector<float> positions;        // x0 y0 z0 x1 y1 z1 ..., millimetres, LPS
  std::vector<std::uint32_t> indices;  // three per triangle, each < vertex_count()

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return indices.size() / 3; }
};

// ---------------------------------------------------------------------------
// Units

enum class Units { mm, cm, m, automatic };
std::string_view units_name(Units units);
// "mm", "cm", "m" or "auto". Error: anything else.
Result<Units> parse_units(std::string_view text);
// Millimetres per unit; precondition: units != automatic.
double millimetres_per_unit(Units units);
// The unit a mesh whose largest bounding-box extent is `extent` (in file
// units) was most likely written in: an adult pair of lungs is 150-300 mm tall
// and about as wide, so extents from 40 up are mm, from 1.5 up cm, below m.
Units guess_units(double extent);

// ---------------------------------------------------------------------------
// Geometry and topology (no allocation unless said)

struct Bounds {
  std::array<double, 3> min{0, 0, 0}, max{0, 0, 0};
  std::array<double, 3> extent() const {
    return {max[0] - min[0], max[1] - min[1], max[2] - min[2]};
  }
};
// Bounds of the vertices; all zero for an empty mesh.
Bounds bounds(std::span<const float> positions);

// Signed volume enclosed by the triangles, in mm^3 (divergence theorem, summed
// in double). Meaningful for closed, consistently oriented meshes. Expects
// every index < positions.size()/3 (not checked: use on validated meshes).
double signed_volume_mm3(std::span<const float> positions, std::span<const std::uint32_t> indices);
inline double volume_ml(const Mesh& mesh) {
  return signed_volume_mm3(mesh.positions, mesh.indices) / 1000.0;
}

struct Topology {
  std::size_t components = 0;            // vertex-connected pieces
  std::size_t boundary_edges = 0;        // edges with one triangle: the surface is open
  std::size_t nonmanifold_edges = 0;     // edges with three or more triangles
  std::size_t inconsistent_edges = 0;    // two triangles that cross the edge the same way
  std::size_t nonmanifold_vertices = 0;  // vertices whose triangles form more than one fan
  std::size_t unreferenced_vertices = 0;
  bool closed() const { return boundary_edges == 0 && nonmanifold_edges == 0; }
  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
  bool oriented() const { return inconsistent_edges == 0; }
};
// Edge and vertex topology. Allocates O(triangles) scratch. Expects valid
// indices (as every Mesh this module returns has).
Topology analyze(const Mesh& mesh);

// The vertex graph in compressed rows: the neighbours of vertex v are
// neighbours[offsets[v] .. offsets[v+1]), sorted, each once.
struct VertexGraph {
  std::vector<std::uint32_t> offsets;  // vertex_count + 1 entries
  std::vector<std::uint32_t> neighbours;
};
VertexGraph vertex_graph(const Mesh& mesh);

// ---------------------------------------------------------------------------
// Loading and cleaning

struct LoadOptions {
  Units units = Units::automatic;
  std::uint64_t max_file_bytes = std::uint64_t{2} << 30;  // 2 GiB: refuse larger files unread
  std::size_t max_vertices = std::size_t{1} << 25;        // 33.5 M vertices before welding
  std::size_t max_triangles = std::size_t{1} << 25;       // 33.5 M triangles
  // glTF: levels of the node hierarchy (assimp recurses once per level), and
  // entries in each of its lists (nodes, meshes, accessors, buffers, ...).
  std::size_t max_node_depth = 256;
  std::size_t max_scene_objects = std::size_t{1} << 20;
  // Files a mesh refers to (glTF buffers and images, OBJ material libraries)
  // must lie inside the mesh's own folder, symlinks resolved, unless allowed.
  bool allow_outside_references = false;
  bool require_closed = false;  // refuse open or non-manifold surfaces (volume needs them closed)
};

// What cleaning did, for the log.
struct LoadReport {
  Units units = Units::mm;       // the unit the input was read in (decided, if automatic)
  bool units_guessed = false;    // `units` came from guess_units
  double largest_extent = 0.0;   // largest bounding-box extent, in input units
  std::size_t input_vertices = 0, input_triangles = 0;
  std::size_t non_triangles_skipped = 0;  // points and lines in the file
  std::size_t welded_vertices = 0;        // vertices merged into another by welding
  std::size_t degenerate_removed = 0;     // triangles with a repeated vertex after welding
  std::size_t duplicate_removed = 0;      // triangles over the same three vertices as an earlier one
  std::size_t triangles_reoriented = 0;   // flipped to agree with their neighbours
  std::size_t components_flipped = 0;     // closed pieces turned inside out to positive volume
  Topology topology;                      // of the cleaned mesh
  // What the content is: "OBJ", "ASCII STL", "binary STL", "PLY", "glTF", "GLB" or "builtin".
  std::string format;
  bool format_differs_from_name = false;  // the extension names another format: the content decided
  std::vector<std::string> references_refused;  // files outside the folder the mesh asked for (not opened)
};

struct LoadedMesh {
  Mesh mesh;
  LoadReport report;
  std::string source;  // the path or the builtin source string it came from
};

// Reads OBJ, STL (ASCII or binary), PLY (ASCII or binary), glTF 2.0 or GLB
// through assimp, keeps triangles (node transforms applied, all meshes of the
// file merged: several components are fine), then cleans it with
// clean_triangles. The format is decided by the content (magic bytes and
// header), never by the name; a binary STL, which has no magic, is recognised
// by its size or, failing that, by the .stl extension. Before assimp reads a
// byte, every count the file claims is checked against the bytes that carry it
// and against `options`: PLY element counts, STL facets, OBJ vertices and face
// corners, GLB header and chunk lengths, glTF JSON nesting, node hierarchy
// depth (and cycles, and nodes with two parents), list lengths, buffer, view
// and accessor extents, and every external uri (see allow_outside_references).
// Errors: Code::io when `path` is missing, not a regular file, unreadable;
// Code::parse when it is larger than max_file_bytes, its content is no format
// above, a claimed size or depth breaks a limit (the message names the limit),
// a reference leaves the folder, assimp refuses it, or cleaning does (see
// clean_triangles). Allocates the mesh and O(size) scratch.
Result<LoadedMesh> load_file(const std::filesystem::path& path, const LoadOptions& options);

// The cleaning pipeline on a raw triangle list in input units (what load_file
// does after parsing): checks counts against options, every index in range and
// every referenced coordinate finite; welds bitwise-equal positions
// (meshoptimizer) and drops unreferenced vertices; removes degenerate and
// duplicate triangles; decides units and scales to mm; orients every piece
// consistently and turns closed pieces with negative volume inside out.
// `name` is used in error messages. Errors (Code::parse): an index out of
// range, a non-finite coordinate, no triangle left, a surface whose triangles
// cannot be oriented consistently (a Moebius strip), and with require_closed
// an open or non-manifold surface or a non-positive volume.
Result<LoadedMesh> clean_triangles(std::vector<float> positions, std::vector<std::uint32_t> indices,
                                   const LoadOptions& options, std::string_view name);

// ---------------------------------------------------------------------------
// The built-in lung

constexpr std::size_t kBuiltinMinVertices = 1'000;
constexpr std::size_t kBuiltinMaxVertices = 4'000'000;
constexpr std::size_t kBuiltinDefaultVertices = 100'000;
constexpr double kBuiltinVolumeMl = 2400.0;  // functional residual capacity (seed, section 5)

// A procedural pair of adult lungs in LPS millimetres: rounded apex, convex
// costal surface, concave diaphragmatic base with the costophrenic sulcus
// lower posteriorly, flat mediastinal side with the hilum, a cardiac notch on
// the left, the right lung shorter over the liver. Two closed, manifold,
// outward-oriented components, total volume kBuiltinVolumeMl (to float
// rounding), vertex count within 6% of `vertices` at 1k and within 2% from
// 10k to 4M.
// Deterministic. Error (invalid_argument): `vertices` outside
// [kBuiltinMinVertices, kBuiltinMaxVertices].
Result<Mesh> builtin_lung(std::size_t vertices = kBuiltinDefaultVertices);

// A mesh source, as given everywhere in the project: "builtin" or
// "builtin:VERTICES" (e.g. builtin:250000), or a path to a mesh file.
// Errors: a malformed builtin vertex count, and those of builtin_lung and
// load_file. For builtin sources `options.units` must be mm or automatic.
Result<LoadedMesh> open_source(std::string_view source, const LoadOptions& options);

// ---------------------------------------------------------------------------
// Writing

enum class FileFormat { obj, ply, glb };
// From the file name's extension (.obj, .ply, .glb, any case).
// Error (invalid_argument): any other extension.
Result<FileFormat> format_for_path(const std::filesystem::path& path);

// Writes positions and triangles: OBJ (text, mm), PLY (binary little endian,
// mm) or GLB (glTF 2.0 binary, metres as glTF prescribes; the LPS axes are kept
// and recorded in asset.extras). Error (Code::io): the file cannot be written.
Status write_file(const Mesh& mesh, const std::filesystem::path& path);
Status write_file(const Mesh& mesh, const std::filesystem::path& path, FileFormat format);

}  // namespace lungstream::mesh
