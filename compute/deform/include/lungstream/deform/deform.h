// The deformation model of seed section 3 and 3.1 and the deformers that apply it.
//
// Once per mesh, build_model precomputes a displacement field: a force on the
// surface (outward on the costal surface, inferior on the diaphragm), shared
// with mesh neighbours in proportion to their compliance until it settles,
// times a regional compliance (pleural pressure gradient along gravity, the
// mediastinal side and hilum nearly fixed). Every frame the deformed mesh is
//     positions = base + s * field
// so its enclosed volume is a cubic polynomial in s, whose coefficients are
// precomputed: the s that gives the PV driver's volume is solved exactly, with
// no pass over the mesh. docs/deformation-model.md gives the discretization and
// the physiology behind each default.
//
// Contract: functions that take user parameters or meshes validate them and
// return an Error with a one-line message (never throw for bad input).
// Deformers allocate nothing per frame; a caller buffer of the wrong size is
// a programming error and throws std::invalid_argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lungstream/codec/codec.h"
#include "lungstream/mesh/mesh.h"
#include "lungstream/result.h"

namespace lungstream::deform {

// ---------------------------------------------------------------------------
// Parameters

// Sets the gravity axis, hence the pleural pressure gradient (section 3.1).
enum class Posture { upright, supine, prone, left_lateral, right_lateral };
std::string_view posture_name(Posture posture);
// "upright", "supine", "prone", "left-lateral" (left side down), "right-lateral".
Result<Posture> parse_posture(std::string_view text);
// The unit vector pointing up, against gravity, in LPS.
std::array<double, 3> up_axis(Posture posture);

// Defaults and their sources: docs/deformation-model.md, "Physiology defaults".
struct FieldParameters {
  Posture posture = Posture::upright;
  // Pleural pressure rises (less negative) by this much per cm down the
  // gravity axis (West; Miller's: about 0.25 cmH2O/cm).
  double pleural_gradient_cmh2o_per_cm = 0.25;
  // Relative compliance gained per cmH2O of less negative pleural pressure:
  // 0.04 makes the base of a 30 cm upright lung 1.3x as compliant as its apex,
  // the 133Xe base:apex ventilation ratio (West).
  double compliance_per_cmh2o = 0.04;
  // Inferior motion of the diaphragmatic dome per litre inspired, 1.66 cm/L
  // (Thorax 1994;49:885). The field is linear in volume, so this per-litre
  // figure is the one that fits it; 0 disables the calibration.
  double diaphragm_mm_per_litre = 16.6;
  // Motion of the mediastinal surface and hilum relative to a free surface.
  double mediastinal_fraction = 0.15;
  // Force sharing: the fraction of its force a vertex passes to its neighbours
  // in each round (the rest it keeps), and when to stop.
  double share = 0.8;
  double tolerance = 1e-5;  // largest change of a unit force in the last round
  int max_iterations = 2000;
  unsigned threads = 0;  // for the precomputation; 0 = hardware concurrency
};
// The first parameter out of range, as a one-line message naming it, or Ok.
Status validate(const FieldParameters& parameters);

// ---------------------------------------------------------------------------
// The model

// V(s) = c[0] + c[1] s + c[2] s^2 + c[3] s^3, in mm^3.
struct VolumePolynomial {
  std::array<double, 4> c{0, 0, 0, 0};
  double operator()(double s) const { return c[0] + s * (c[1] + s * (c[2] + s * c[3])); }
  double derivative(double s) const { return c[1] + s * (2 * c[2] + s * 3 * c[3]); }
};

// The exact volume polynomial of base + s * field over the triangles (double
// sums). Expects field.size() == base.size() and valid indices.
VolumePolynomial volume_polynomial(std::span<const float> base, std::span<const float> field,
                                   std::span<const std::uint32_t> indices);

// What the precomputation found, for the log and the tests.
struct FieldReport {
  int iterations = 0;            // rounds of force sharing
  double last_change = 0.0;      // largest change in the last round
  bool calibrated = false;       // the diaphragm gain meets diaphragm_mm_per_litre
  double diaphragm_gain = 1.0;   // weight of the diaphragmatic force against the costal one
  double dome_mm_per_litre = 0;  // mean inferior motion of the dome per litre, as built
  double diaphragm_share = 0;    // fraction of dV/ds that the diaphragmatic force carries
  std::size_t dome_vertices = 0;
  bool mediastinum_found = false;  // lungs on both sides of the midline, medial faces found
};

struct DeformationModel {
  std::vector<float> base;               // rest positions, xyz, mm (LPS)
  std::vector<std::uint32_t> indices;    // the mesh's triangles
  std::vector<std::int16_t> field;       // displacement per unit s, xyz, in steps of field_scale
  float field_scale = 0.0f;              // mm per step of `field`
  VolumePolynomial volume;               // enclosed volume of base + s * field, mm^3
  double rest_volume_ml = 0.0;           // volume(0) / 1000
  FieldParameters parameters;
  FieldReport report;

  std::size_t vertex_count() const { return base.size() / 3; }
  // The field of vertex v in mm per unit s. s is scaled so that dV/ds = 1 ml
  // at rest: s is, to first order, the millilitres above the rest volume.
  std::array<float, 3> displacement(std::size_t v) const;
  // The s whose mesh encloses volume_ml, on the monotone branch through s = 0.
  // Error (invalid_argument): a volume that is not finite, or outside a
  // quarter to four times the rest volume (residual volume to total lung
  // capacity is about 0.5 to 2.5 times FRC), or one this field cannot reach
  // before the volume stops growing.
  Result<double> scalar_for_volume(double volume_ml) const;
  // The PV driver's volume with the mesh's rest volume standing for FRC: the
  // mesh is scaled relatively, to rest_volume_ml * pv_volume_ml / frc_ml.
  Result<double> scalar_for_breath(double pv_volume_ml, double frc_ml) const;
};

// Precomputes the field and its volume polynomial. Copies the mesh.
// Errors (invalid_argument): invalid parameters; a mesh that is not closed and
// manifold, or encloses no positive volume (load it with require_closed); a
// field that does not inflate the mesh. Allocates O(vertices) scratch.
Result<DeformationModel> build_model(const mesh::Mesh& mesh, const FieldParameters& parameters = {});

// ---------------------------------------------------------------------------
// Deformers

// Area-weighted vertex normals of a triangle mesh, unit length (zero for a
// vertex with no area). The single-threaded reference; writes 3 floats a
// vertex into `normals` (size must equal positions.size(), else throws).
void vertex_normals(std::span<const float> positions, std::span<const std::uint32_t> indices,
                    std::span<float> normals);

enum class Backend { cpu, vulkan, automatic };
std::string_view backend_name(Backend backend);
// "cpu", "vulkan" or "auto".
Result<Backend> parse_backend(std::string_view text);

// What a program asks of a deformer; lungstream::vulkan::make_deformer (the
// factory that knows both backends) takes it.
struct DeformerOptions {
  Backend backend = Backend::automatic;
  unsigned threads = 0;  // CPU worker threads, the caller's included; 0 = hardware concurrency
  std::string gpu;       // --gpu NAME|INDEX; empty: the factory's order of devices
  codec::Grid grid;      // the stream's grid, on which wait() gives the integers
};

// Applies a model every frame: the CPU reference, or the GPU with the same
// positions and integers bit for bit.
//
// The pipelined form: submit(s) starts the frame of scalar s and returns its
// ticket; wait(ticket) gives its positions (base + s * field) and their
// integers on grid() (codec::quantize's). Two frames can be in flight; a
// submit while two are waits for the older first. A frame's views stay valid
// until the frame two tickets later is submitted. A backend may do the work
// in wait() instead of submit() (the CPU reference does; the GPU starts at
// submit, so a caller that submits ahead overlaps it with its own work).
//
// Thread-compatible: one call at a time.
class Deformer {
 public:
  struct Frame {
    std::span<const float> positions;         // xyz per vertex, mm
    std::span<const std::int32_t> quantized;  // xyz per vertex, grid units
  };

  virtual ~Deformer() = default;
  virtual std::string_view backend() const = 0;  // "cpu" or "vulkan"
  virtual unsigned threads() const = 0;
  virtual const DeformationModel& model() const = 0;
  virtual const codec::Grid& grid() const = 0;

  // Errors: the GPU's (a lost device).
  virtual Result<std::uint64_t> submit(double s) = 0;
  // Errors (invalid_argument): a ticket never given or expired, a position
  // off the int32 grid; the GPU's (a lost device).
  virtual Result<Frame> wait(std::uint64_t ticket) = 0;

  // The one-shot form: positions = base + s * field into a caller buffer of
  // 3 * model().vertex_count() floats (else throws std::invalid_argument); no
  // integers. Throws std::runtime_error if the GPU fails mid-run.
  virtual void deform(double s, std::span<float> positions) = 0;
  // Unit area-weighted normals of `positions` over the model's triangles, as
  // vertex_normals computes them; both spans 3 * vertex_count() floats.
  virtual void normals(std::span<const float> positions, std::span<float> normals) = 0;
};

// The CPU reference backend (the factory, lungstream::vulkan::make_deformer,
// calls it for `cpu`). `threads` as in DeformerOptions. The pipelined form
// deforms and quantizes in one pass over chunks of vertices, which the
// threads take in turn, with the widest kernel the CPU runs (AVX-512, else
// AVX2, else portable code; the environment variable
// LUNGSTREAM_CPU_KERNEL=portable|avx2|avx512 forces one), every kernel giving
// the same bits as deform() followed by codec::quantize. Errors
// (invalid_argument): no model, more than 1024 threads, an invalid grid, a
// LUNGSTREAM_CPU_KERNEL this CPU cannot run.
// Allocates the deformer, its worker threads and a vertex-to-triangle table
// for normals; the pipelined form's two frames of positions and integers on
// its first use.
Result<std::unique_ptr<Deformer>> make_cpu_deformer(std::shared_ptr<const DeformationModel> model,
                                                    unsigned threads, const codec::Grid& grid);

}  // namespace lungstream::deform
