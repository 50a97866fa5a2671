#pragma once

/// @file
/// Batched SSV distances: many pairs of one type in one call, structure-of-arrays (SoA) in and
/// out, SIMD across pairs.
///
/// Pair i of a batch is A = a[i], B = b[i]. Each function writes, per pair, the signed distance
/// and the unit direction n_BA exactly as distance() defines them (SsvDistance), and, if the
/// witness spans are given, the witness points on both cores. Surface witnesses follow as
/// p_core_A - r_A n_BA and p_core_B + r_B n_BA; the core distance as distance + r_A + r_B.
///
/// The kernels are the scalar ones of distance.hpp (same formulas, same order of operations,
/// no floating-point contraction), with every branch replaced by a select; the rare pairs whose
/// cores touch (core distance <= kTouchingDistance) get their direction from the scalar rule in
/// a second pass, as do (entirely) point-triangle pairs whose triangle has no plane. The results
/// equal distance()'s to rounding (tested to 1e-12 relative, point-triangle bit for bit; in
/// practice bit for bit for all).
///
/// Speed: the kernels stream all their columns at once, so they are limited by the caches, not
/// the arithmetic. Columns (of the inputs and of the output) that start a multiple of 4 KiB
/// apart fall into one L1 set and evict each other, which can halve the speed (how much
/// depends on where the allocations land); SsvArrays and BatchResults space their columns by
/// batch_column_stride(), and callers with their own arrays can do the same.
///
/// Instruction sets: the library is built for baseline x86-64 and also compiles the kernels for
/// AVX2 and AVX-512 (x86-64 only); the first call picks the best one the CPU supports
/// (batch_isa()). Elsewhere only the baseline build exists. Allocation-free.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/ssv.hpp"

namespace hurdle::geometry {

/// Point-SSVs in SoA layout: SSV i is the sphere of radius r[i] [m] around (x[i], y[i], z[i]).
/// All spans of one size; finite coordinates and r >= 0 (what Ssv guarantees) are preconditions.
struct PointBatch {
  std::span<const double> x, y, z, r;
  std::size_t size() const { return x.size(); }
};

/// Line-SSVs in SoA layout: SSV i is the capsule of radius r[i] [m] around the segment from
/// (x0[i], y0[i], z0[i]) to (x1[i], y1[i], z1[i]); zero-length segments are valid.
struct LineBatch {
  std::span<const double> x0, y0, z0, x1, y1, z1, r;
  std::size_t size() const { return x0.size(); }
};

/// Triangle-SSVs in SoA layout: SSV i is the radius-r[i] [m] swept sphere around the triangle
/// with vertices (x0[i], y0[i], z0[i]), (x1[i], y1[i], z1[i]), (x2[i], y2[i], z2[i]). Degenerate
/// (collinear or collapsed) triangles are valid; whether a triangle has a plane is decided by
/// has_plane() of these vertices, as Ssv::triangle() decides Ssv::planar().
struct TriangleBatch {
  std::span<const double> x0, y0, z0, x1, y1, z1, x2, y2, z2, r;
  std::size_t size() const { return x0.size(); }
};

/// Where a batch writes its results, SoA, one element per pair. `distance` and `n_x/n_y/n_z`
/// (n_BA) are required; the core witnesses p_core_A (`a_x/a_y/a_z`) and p_core_B
/// (`b_x/b_y/b_z`) are written only if their spans are non-empty (all six or none). Output spans
/// must not overlap the inputs or each other.
struct BatchOutput {
  std::span<double> distance;
  std::span<double> n_x, n_y, n_z;
  std::span<double> a_x = {}, a_y = {}, a_z = {};
  std::span<double> b_x = {}, b_y = {}, b_z = {};
};

/// Instruction sets the batch kernels exist for.
enum class BatchIsa : std::uint8_t {
  kBaseline = 0,  ///< what the library is compiled for (SSE2 on x86-64)
  kAvx2 = 1,      ///< AVX2, 4 doubles per vector (x86-64 only)
  kAvx512 = 2,    ///< AVX-512F, 8 doubles per vector (x86-64 only)
};

/// "baseline", "avx2" or "avx512".
const char* to_string(BatchIsa isa);
/// True if this build has kernels for `isa` and this CPU can run them.
bool batch_isa_supported(BatchIsa isa);
/// The instruction set the functions without an explicit one use: the best supported.
BatchIsa batch_isa();

/// Point-point: A = a[i], B = b[i]. Witnesses, if asked for, are the centres. Throws
/// std::invalid_argument if a span's size differs from a.size() (naming the span).
void point_point_distances(const PointBatch& a, const PointBatch& b, const BatchOutput& out);
/// Point-line: A = the point-SSV a[i], B = the line-SSV b[i]. Throws like point_point_distances.
void point_line_distances(const PointBatch& a, const LineBatch& b, const BatchOutput& out);
/// Line-line (capsule-capsule): A = a[i], B = b[i]; parallel, crossing and zero-length segments
/// as distance() handles them. Throws like point_point_distances.
void line_line_distances(const LineBatch& a, const LineBatch& b, const BatchOutput& out);
/// Point-triangle: A = the point-SSV a[i], B = the triangle-SSV b[i]. Triangles with a plane
/// take the vector kernel (every Voronoi region's candidate, then a select); degenerate ones,
/// like touching pairs, are computed by the scalar distance() in a second pass. Throws like
/// point_point_distances.
void point_triangle_distances(const PointBatch& a, const TriangleBatch& b, const BatchOutput& out);

/// The same with an explicit instruction set (for tests and benchmarks). Throws
/// std::invalid_argument if !batch_isa_supported(isa).
void point_point_distances(const PointBatch& a, const PointBatch& b, const BatchOutput& out,
                           BatchIsa isa);
void point_line_distances(const PointBatch& a, const LineBatch& b, const BatchOutput& out,
                          BatchIsa isa);
void line_line_distances(const LineBatch& a, const LineBatch& b, const BatchOutput& out,
                         BatchIsa isa);
void point_triangle_distances(const PointBatch& a, const TriangleBatch& b, const BatchOutput& out,
                              BatchIsa isa);

/// The distance in doubles between the starts of two adjacent columns that SsvArrays and
/// BatchResults use for n elements: whole 64-byte cache lines, an odd number of them. Columns a
/// multiple of 4 KiB apart (n = 512, 1024, ...) would all fall into the same L1 cache set at
/// each index and evict each other; with an odd number of lines between them the columns of one
/// array are in distinct sets at every index.
std::size_t batch_column_stride(std::size_t n);

/// Owning SoA storage for SSVs of one type (points, lines or triangles), filled from Ssv
/// objects. Reuse one across cycles: assign() allocates only when the count grows.
class SsvArrays {
 public:
  /// Copies `ssvs` (all of type `type`). Throws std::invalid_argument on an SSV of another type
  /// (naming its index).
  void assign(SsvType type, std::span<const Ssv> ssvs);
  std::size_t size() const { return size_; }
  SsvType type() const { return type_; }
  /// Views (valid until the next assign()). Throws std::logic_error on the wrong type.
  PointBatch points() const;
  LineBatch lines() const;
  TriangleBatch triangles() const;

 private:
  std::size_t size_ = 0;
  SsvType type_ = SsvType::kPoint;
  // Coordinates: vertex 0 in columns 0-2, vertex 1 (lines, triangles) in 3-5, radius in 6,
  // vertex 2 (triangles) in 7-9; each column a contiguous run of size_ doubles, starting on a
  // cache line, column k at first_ + k * stride_ (see batch_column_stride()).
  std::vector<double> data_;
  std::size_t first_ = 0, stride_ = 0;
  std::span<const double> column(int k) const;
};

/// Owning storage for the results of a batch, SoA; `view()` is what the functions write to.
class BatchResults {
 public:
  /// Room for n pairs; with `witnesses`, also the core witnesses. Allocates only when growing.
  void resize(std::size_t n, bool witnesses);
  std::size_t size() const { return size_; }
  bool has_witnesses() const { return witnesses_; }
  BatchOutput view();

  double distance(std::size_t i) const { return column(0)[i]; }
  Eigen::Vector3d n_BA(std::size_t i) const { return vec(1, i); }
  /// Only with witnesses.
  Eigen::Vector3d p_core_A(std::size_t i) const { return vec(4, i); }
  Eigen::Vector3d p_core_B(std::size_t i) const { return vec(7, i); }

 private:
  std::size_t size_ = 0;
  bool witnesses_ = false;
  // Columns: distance, n (3), p_core_A (3), p_core_B (3), laid out as in SsvArrays.
  std::vector<double> data_;
  std::size_t first_ = 0, stride_ = 0;
  const double* column(int k) const {
    return data_.data() + first_ + static_cast<std::size_t>(k) * stride_;
  }
  Eigen::Vector3d vec(int k, std::size_t i) const {
    return {column(k)[i], column(k + 1)[i], column(k + 2)[i]};
  }
};

}  // namespace hurdle::geometry
