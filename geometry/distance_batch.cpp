#include "geometry/distance_batch.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "geometry/distance.hpp"

// This file is compiled with -ffp-contract=off (no fused multiply-adds, so every lane rounds
// like the scalar kernels in distance.hpp), -fno-math-errno and -fno-trapping-math (so that
// sqrt and the selects vectorise); see geometry/CMakeLists.txt.

#if defined(__x86_64__) && defined(__GNUC__)
#define HURDLE_BATCH_X86 1
#else
#define HURDLE_BATCH_X86 0
#endif

namespace hurdle::geometry {
namespace {

// Raw SoA pointers of one call. The spans were checked for size; no output aliases an input.
struct Args {
  std::size_t n;
  // x0 y0 z0 [x1 y1 z1] r [x2 y2 z2]: vertex 0 at 0-2, vertex 1 (lines, triangles) at 3-5, the
  // radius at 6, vertex 2 (triangles) at 7-9, as SsvArrays stores them.
  const double* a[10];
  const double* b[10];
  double* o[10];  // distance, n_x, n_y, n_z, a_x, a_y, a_z, b_x, b_y, b_z
  bool witnesses;
};

#define HURDLE_RESTRICT __restrict__
#define HURDLE_ALWAYS_INLINE inline __attribute__((always_inline))
// Outputs never overlap inputs (a precondition): without this the compiler would version the
// loops with more run-time alias checks than it allows and not vectorise them at all.
#define HURDLE_NO_ALIAS _Pragma("GCC ivdep")

// The loops below are the scalar kernels with selects for branches; written as plain loops over
// restrict pointers so that the compiler vectorises them for whatever target the calling
// wrapper has. Each returns how many pairs touch (core distance <= kTouchingDistance): those
// got n_BA = 0 and are fixed afterwards.

// Signed distance and n_BA from d_BA = p_core_A - p_core_B, as make_ssv_distance() does.
#define HURDLE_FINISH(i, dx, dy, dz, ra, rb)                                        \
  do {                                                                              \
    const double d2 = dx * dx + dy * dy + dz * dz;                                  \
    const double cd = std::sqrt(d2);                                                \
    const bool apart = cd > kTouchingDistance;                                      \
    const double inv = apart ? cd * (1.0 / d2) : 0.0;                               \
    touching = apart ? touching : touching + 1; /* this form vectorises for SSE2 */ \
    o_d[i] = cd - ra - rb;                                                          \
    o_nx[i] = dx * inv;                                                             \
    o_ny[i] = dy * inv;                                                             \
    o_nz[i] = dz * inv;                                                             \
  } while (false)

#define HURDLE_OUTPUTS                   \
  double* HURDLE_RESTRICT o_d = k.o[0];  \
  double* HURDLE_RESTRICT o_nx = k.o[1]; \
  double* HURDLE_RESTRICT o_ny = k.o[2]; \
  double* HURDLE_RESTRICT o_nz = k.o[3]; \
  double* HURDLE_RESTRICT o_ax = k.o[4]; \
  double* HURDLE_RESTRICT o_ay = k.o[5]; \
  double* HURDLE_RESTRICT o_az = k.o[6]; \
  double* HURDLE_RESTRICT o_bx = k.o[7]; \
  double* HURDLE_RESTRICT o_by = k.o[8]; \
  double* HURDLE_RESTRICT o_bz = k.o[9]; \
  (void)o_ax, (void)o_ay, (void)o_az, (void)o_bx, (void)o_by, (void)o_bz

template <bool kWitnesses>
HURDLE_ALWAYS_INLINE std::size_t point_point_loop(const Args& k) {
  const double* HURDLE_RESTRICT ax = k.a[0];
  const double* HURDLE_RESTRICT ay = k.a[1];
  const double* HURDLE_RESTRICT az = k.a[2];
  const double* HURDLE_RESTRICT ar = k.a[6];
  const double* HURDLE_RESTRICT bx = k.b[0];
  const double* HURDLE_RESTRICT by = k.b[1];
  const double* HURDLE_RESTRICT bz = k.b[2];
  const double* HURDLE_RESTRICT br = k.b[6];
  HURDLE_OUTPUTS;
  std::size_t touching = 0;
  HURDLE_NO_ALIAS
  for (std::size_t i = 0; i < k.n; ++i) {
    const double dx = ax[i] - bx[i];
    const double dy = ay[i] - by[i];
    const double dz = az[i] - bz[i];
    HURDLE_FINISH(i, dx, dy, dz, ar[i], br[i]);
    if constexpr (kWitnesses) {
      o_ax[i] = ax[i];
      o_ay[i] = ay[i];
      o_az[i] = az[i];
      o_bx[i] = bx[i];
      o_by[i] = by[i];
      o_bz[i] = bz[i];
    }
  }
  return touching;
}

// closest_point_on_segment(p, b0, b1) without branches.
template <bool kWitnesses>
HURDLE_ALWAYS_INLINE std::size_t point_line_loop(const Args& k) {
  const double* HURDLE_RESTRICT px = k.a[0];
  const double* HURDLE_RESTRICT py = k.a[1];
  const double* HURDLE_RESTRICT pz = k.a[2];
  const double* HURDLE_RESTRICT ar = k.a[6];
  const double* HURDLE_RESTRICT x0 = k.b[0];
  const double* HURDLE_RESTRICT y0 = k.b[1];
  const double* HURDLE_RESTRICT z0 = k.b[2];
  const double* HURDLE_RESTRICT x1 = k.b[3];
  const double* HURDLE_RESTRICT y1 = k.b[4];
  const double* HURDLE_RESTRICT z1 = k.b[5];
  const double* HURDLE_RESTRICT br = k.b[6];
  HURDLE_OUTPUTS;
  std::size_t touching = 0;
  HURDLE_NO_ALIAS
  for (std::size_t i = 0; i < k.n; ++i) {
    const double ux = x1[i] - x0[i];
    const double uy = y1[i] - y0[i];
    const double uz = z1[i] - z0[i];
    const double t = (px[i] - x0[i]) * ux + (py[i] - y0[i]) * uy + (pz[i] - z0[i]) * uz;
    const double len2 = ux * ux + uy * uy + uz * uz;
    const double f = t / len2;  // not used where t <= 0 (which covers len2 == 0)
    const bool before = t <= 0.0;
    const bool after = t >= len2;
    const double qx = before ? x0[i] : (after ? x1[i] : x0[i] + ux * f);
    const double qy = before ? y0[i] : (after ? y1[i] : y0[i] + uy * f);
    const double qz = before ? z0[i] : (after ? z1[i] : z0[i] + uz * f);
    const double dx = px[i] - qx;
    const double dy = py[i] - qy;
    const double dz = pz[i] - qz;
    HURDLE_FINISH(i, dx, dy, dz, ar[i], br[i]);
    if constexpr (kWitnesses) {
      o_ax[i] = px[i];
      o_ay[i] = py[i];
      o_az[i] = pz[i];
      o_bx[i] = qx;
      o_by[i] = qy;
      o_bz[i] = qz;
    }
  }
  return touching;
}

HURDLE_ALWAYS_INLINE double clamp01(double x) {
  const double lo = x < 0.0 ? 0.0 : x;  // std::max(x, 0.0)
  return 1.0 < lo ? 1.0 : lo;           // std::min(lo, 1.0)
}

// core::segment_parameters() and segment_segment() without branches: both forms of the line
// solution are computed and the near-parallel one selected where the cheap one cancels.
template <bool kWitnesses>
HURDLE_ALWAYS_INLINE std::size_t line_line_loop(const Args& k) {
  const double* HURDLE_RESTRICT ax0 = k.a[0];
  const double* HURDLE_RESTRICT ay0 = k.a[1];
  const double* HURDLE_RESTRICT az0 = k.a[2];
  const double* HURDLE_RESTRICT ax1 = k.a[3];
  const double* HURDLE_RESTRICT ay1 = k.a[4];
  const double* HURDLE_RESTRICT az1 = k.a[5];
  const double* HURDLE_RESTRICT ar = k.a[6];
  const double* HURDLE_RESTRICT bx0 = k.b[0];
  const double* HURDLE_RESTRICT by0 = k.b[1];
  const double* HURDLE_RESTRICT bz0 = k.b[2];
  const double* HURDLE_RESTRICT bx1 = k.b[3];
  const double* HURDLE_RESTRICT by1 = k.b[4];
  const double* HURDLE_RESTRICT bz1 = k.b[5];
  const double* HURDLE_RESTRICT br = k.b[6];
  HURDLE_OUTPUTS;
  std::size_t touching = 0;
  HURDLE_NO_ALIAS
  for (std::size_t i = 0; i < k.n; ++i) {
    const double d1x = ax1[i] - ax0[i], d1y = ay1[i] - ay0[i], d1z = az1[i] - az0[i];
    const double d2x = bx1[i] - bx0[i], d2y = by1[i] - by0[i], d2z = bz1[i] - bz0[i];
    const double rx = ax0[i] - bx0[i], ry = ay0[i] - by0[i], rz = az0[i] - bz0[i];
    const double a = d1x * d1x + d1y * d1y + d1z * d1z;
    const double e = d2x * d2x + d2y * d2y + d2z * d2z;
    const double b = d1x * d2x + d1y * d2y + d1z * d2z;
    const double c = d1x * rx + d1y * ry + d1z * rz;
    const double f = d2x * rx + d2y * ry + d2z * rz;
    // n = d1 x d2 and n . (d2 x r), the cross-product form (Lagrange's identity).
    const double nx = d1y * d2z - d1z * d2y;
    const double ny = d1z * d2x - d1x * d2z;
    const double nz = d1x * d2y - d1y * d2x;
    const double mx = d2y * rz - d2z * ry;
    const double my = d2z * rx - d2x * rz;
    const double mz = d2x * ry - d2y * rx;
    const double ae = a * e;
    const double denom_dot = a * e - b * b;
    const bool near_parallel = denom_dot <= 1e-6 * ae;
    const double denom = near_parallel ? nx * nx + ny * ny + nz * nz : denom_dot;
    const double num = near_parallel ? nx * mx + ny * my + nz * mz : b * f - c * e;
    const bool skew = denom > core::detail::kParallelSin2 * ae;
    const double inv_e = e > core::detail::kPointLengthSquared ? 1.0 / e : 0.0;
    const double inv_a = a > core::detail::kPointLengthSquared ? 1.0 / a : 0.0;
    const double s0 = skew ? clamp01(num / denom) : 0.0;
    const double t = clamp01((b * s0 + f) * inv_e);
    const double s = clamp01((b * t - c) * inv_a);
    const double px = ax0[i] + d1x * s, py = ay0[i] + d1y * s, pz = az0[i] + d1z * s;
    const double qx = bx0[i] + d2x * t, qy = by0[i] + d2y * t, qz = bz0[i] + d2z * t;
    const double dx = px - qx;
    const double dy = py - qy;
    const double dz = pz - qz;
    HURDLE_FINISH(i, dx, dy, dz, ar[i], br[i]);
    if constexpr (kWitnesses) {
      o_ax[i] = px;
      o_ay[i] = py;
      o_az[i] = pz;
      o_bx[i] = qx;
      o_by[i] = qy;
      o_bz[i] = qz;
    }
  }
  return touching;
}

// closest_point_on_planar_triangle() without branches: the candidate of every Voronoi region
// is computed (the same formulas as the scalar walk) and the first region the walk would return
// from is selected. Pairs whose triangle has no plane (has_plane() false) get q = p, so they
// count as touching (n_BA = 0) and are recomputed by the scalar code afterwards.
template <bool kWitnesses>
HURDLE_ALWAYS_INLINE std::size_t point_triangle_loop(const Args& k) {
  const double* HURDLE_RESTRICT px = k.a[0];
  const double* HURDLE_RESTRICT py = k.a[1];
  const double* HURDLE_RESTRICT pz = k.a[2];
  const double* HURDLE_RESTRICT ar = k.a[6];
  const double* HURDLE_RESTRICT x0 = k.b[0];
  const double* HURDLE_RESTRICT y0 = k.b[1];
  const double* HURDLE_RESTRICT z0 = k.b[2];
  const double* HURDLE_RESTRICT x1 = k.b[3];
  const double* HURDLE_RESTRICT y1 = k.b[4];
  const double* HURDLE_RESTRICT z1 = k.b[5];
  const double* HURDLE_RESTRICT br = k.b[6];
  const double* HURDLE_RESTRICT x2 = k.b[7];
  const double* HURDLE_RESTRICT y2 = k.b[8];
  const double* HURDLE_RESTRICT z2 = k.b[9];
  HURDLE_OUTPUTS;
  std::size_t touching = 0;
  HURDLE_NO_ALIAS
  for (std::size_t i = 0; i < k.n; ++i) {
    const double abx = x1[i] - x0[i], aby = y1[i] - y0[i], abz = z1[i] - z0[i];
    const double acx = x2[i] - x0[i], acy = y2[i] - y0[i], acz = z2[i] - z0[i];
    // has_plane(): |ab x ac|^2 > kDegenerateSin2 |ab|^2 |ac|^2.
    const double cx = aby * acz - abz * acy;
    const double cy = abz * acx - abx * acz;
    const double cz = abx * acy - aby * acx;
    const bool planar =
        cx * cx + cy * cy + cz * cz >
        kDegenerateSin2 * (abx * abx + aby * aby + abz * abz) * (acx * acx + acy * acy + acz * acz);
    const double apx = px[i] - x0[i], apy = py[i] - y0[i], apz = pz[i] - z0[i];
    const double d1 = abx * apx + aby * apy + abz * apz;
    const double d2 = acx * apx + acy * apy + acz * apz;
    const double bpx = px[i] - x1[i], bpy = py[i] - y1[i], bpz = pz[i] - z1[i];
    const double d3 = abx * bpx + aby * bpy + abz * bpz;
    const double d4 = acx * bpx + acy * bpy + acz * bpz;
    const double vc = d1 * d4 - d3 * d2;
    const double cpx = px[i] - x2[i], cpy = py[i] - y2[i], cpz = pz[i] - z2[i];
    const double d5 = abx * cpx + aby * cpy + abz * cpz;
    const double d6 = acx * cpx + acy * cpy + acz * cpz;
    const double vb = d5 * d2 - d1 * d6;
    const double va = d3 * d6 - d5 * d4;
    const double d43 = d4 - d3, d56 = d5 - d6;
    // The walk's regions in its order (`&` rather than `&&`: no branches).
    const bool at_a = (d1 <= 0.0) & (d2 <= 0.0);
    const bool at_b = (d3 >= 0.0) & (d4 <= d3);
    const bool on_ab = (vc <= 0.0) & (d1 >= 0.0) & (d3 <= 0.0);
    const bool at_c = (d6 >= 0.0) & (d5 <= d6);
    const bool on_ac = (vb <= 0.0) & (d2 >= 0.0) & (d6 <= 0.0);
    const bool on_bc = (va <= 0.0) & (d43 >= 0.0) & (d56 >= 0.0);
    // The one division the selected region needs: d1 / (d1 - d3) on ab, d2 / (d2 - d6) on ac,
    // (d4 - d3) / ((d4 - d3) + (d5 - d6)) on bc, 1 / (va + vb + vc) inside (the same quotients
    // as the scalar code's; vertex regions use none). Edge priority as in the walk: ab, ac, bc.
    const bool edge = on_ab | on_ac | on_bc;
    double num = on_bc ? d43 : 1.0;
    double den = on_bc ? d43 + d56 : va + vb + vc;
    num = on_ac ? d2 : num;
    den = on_ac ? d2 - d6 : den;
    num = on_ab ? d1 : num;
    den = on_ab ? d1 - d3 : den;
    const double t = num / den;  // inf or NaN only where a vertex (or p, below) is selected
    const double v = vb * t, w = vc * t;
    const bool from_b = !on_ab & !on_ac;  // on bc, if on an edge
    const bool c_wins = at_c & !on_ab;    // vertex c comes after edge ab in the walk
    // Selected from the last region to the first, so that the first that holds wins.
    auto pick = [&](double a0, double b0, double c0, double p0) {
      const double ab0 = b0 - a0, ac0 = c0 - a0;
      const double base = from_b ? b0 : a0;
      const double dir = on_ab ? ab0 : (on_ac ? ac0 : c0 - b0);
      double q = a0 + ab0 * v + ac0 * w;
      q = edge ? base + dir * t : q;
      q = c_wins ? c0 : q;
      q = at_b ? b0 : q;
      q = at_a ? a0 : q;
      return planar ? q : p0;
    };
    const double qx = pick(x0[i], x1[i], x2[i], px[i]);
    const double qy = pick(y0[i], y1[i], y2[i], py[i]);
    const double qz = pick(z0[i], z1[i], z2[i], pz[i]);
    const double dx = px[i] - qx;
    const double dy = py[i] - qy;
    const double dz = pz[i] - qz;
    HURDLE_FINISH(i, dx, dy, dz, ar[i], br[i]);
    if constexpr (kWitnesses) {
      o_ax[i] = px[i];
      o_ay[i] = py[i];
      o_az[i] = pz[i];
      o_bx[i] = qx;
      o_by[i] = qy;
      o_bz[i] = qz;
    }
  }
  return touching;
}

#undef HURDLE_FINISH
#undef HURDLE_OUTPUTS

using Kernel = std::size_t (*)(const Args&);
struct Kernels {
  Kernel point_point, point_line, line_line, point_triangle;
};

// One set of kernels per instruction set: the same loops, vectorised for the wrapper's target.
#define HURDLE_KERNELS(name, target)                                                            \
  target std::size_t point_point_##name(const Args& k) {                                        \
    return k.witnesses ? point_point_loop<true>(k) : point_point_loop<false>(k);                \
  }                                                                                             \
  target std::size_t point_line_##name(const Args& k) {                                         \
    return k.witnesses ? point_line_loop<true>(k) : point_line_loop<false>(k);                  \
  }                                                                                             \
  target std::size_t line_line_##name(const Args& k) {                                          \
    return k.witnesses ? line_line_loop<true>(k) : line_line_loop<false>(k);                    \
  }                                                                                             \
  target std::size_t point_triangle_##name(const Args& k) {                                     \
    return k.witnesses ? point_triangle_loop<true>(k) : point_triangle_loop<false>(k);          \
  }                                                                                             \
  constexpr Kernels kKernels_##name{&point_point_##name, &point_line_##name, &line_line_##name, \
                                    &point_triangle_##name};

HURDLE_KERNELS(baseline, )
#if HURDLE_BATCH_X86
HURDLE_KERNELS(avx2, __attribute__((target("avx2"))))
HURDLE_KERNELS(avx512, __attribute__((target("avx512f,prefer-vector-width=512"))))
#endif
#undef HURDLE_KERNELS

const Kernels& kernels(BatchIsa isa) {
#if HURDLE_BATCH_X86
  if (isa == BatchIsa::kAvx512) return kKernels_avx512;
  if (isa == BatchIsa::kAvx2) return kKernels_avx2;
#endif
  (void)isa;
  return kKernels_baseline;
}

// `prefix` + `name` names the span in the message (built only when it is thrown).
void check_size(const char* function, const char* prefix, const char* name, std::size_t got,
                std::size_t expected) {
  if (got != expected) {
    throw std::invalid_argument(std::string(function) + ": expected " + std::to_string(expected) +
                                " elements in " + prefix + name + " (a.size()), got " +
                                std::to_string(got));
  }
}

void add_points(const char* function, const char* side, const PointBatch& p, std::size_t n,
                const double* (&dst)[10]) {
  const std::span<const double>* spans[4] = {&p.x, &p.y, &p.z, &p.r};
  const char* names[4] = {"x", "y", "z", "r"};
  const int slots[4] = {0, 1, 2, 6};
  for (int j = 0; j < 4; ++j) {
    check_size(function, side, names[j], spans[j]->size(), n);
    dst[slots[j]] = spans[j]->data();
  }
}

void add_lines(const char* function, const char* side, const LineBatch& l, std::size_t n,
               const double* (&dst)[10]) {
  const std::span<const double>* spans[7] = {&l.x0, &l.y0, &l.z0, &l.x1, &l.y1, &l.z1, &l.r};
  const char* names[7] = {"x0", "y0", "z0", "x1", "y1", "z1", "r"};
  for (int j = 0; j < 7; ++j) {
    check_size(function, side, names[j], spans[j]->size(), n);
    dst[j] = spans[j]->data();
  }
}

void add_triangles(const char* function, const char* side, const TriangleBatch& t, std::size_t n,
                   const double* (&dst)[10]) {
  const std::span<const double>* spans[10] = {&t.x0, &t.y0, &t.z0, &t.x1, &t.y1,
                                              &t.z1, &t.r,  &t.x2, &t.y2, &t.z2};
  const char* names[10] = {"x0", "y0", "z0", "x1", "y1", "z1", "r", "x2", "y2", "z2"};
  for (int j = 0; j < 10; ++j) {
    check_size(function, side, names[j], spans[j]->size(), n);
    dst[j] = spans[j]->data();
  }
}

void add_output(const char* function, const BatchOutput& out, std::size_t n, Args& k) {
  const std::span<double>* spans[10] = {&out.distance, &out.n_x, &out.n_y, &out.n_z, &out.a_x,
                                        &out.a_y,      &out.a_z, &out.b_x, &out.b_y, &out.b_z};
  const char* names[10] = {"distance", "n_x", "n_y", "n_z", "a_x",
                           "a_y",      "a_z", "b_x", "b_y", "b_z"};
  k.witnesses = !out.a_x.empty();
  for (int j = 0; j < 10; ++j) {
    if (j < 4 || k.witnesses) {
      check_size(function, "out.", names[j], spans[j]->size(), n);
      k.o[j] = spans[j]->data();
    } else {
      check_size(function, "out.", names[j], spans[j]->size(), 0);
      k.o[j] = nullptr;
    }
  }
}

void require_supported(const char* function, BatchIsa isa) {
  if (!batch_isa_supported(isa)) {
    throw std::invalid_argument(std::string(function) + ": instruction set " + to_string(isa) +
                                " is not supported by this build or CPU");
  }
}

Eigen::Vector3d vertex(const double* const c[10], std::size_t i, int v) {
  const int first = v == 2 ? 7 : 3 * v;  // the radius is at 6
  return {c[first][i], c[first + 1][i], c[first + 2][i]};
}

// The touching pairs (n_BA written as 0): the scalar rule of detail::touching_direction(), on
// radius-0 copies (the direction does not depend on the radii).
void fix_touching(const Args& k, SsvType ta, SsvType tb) {
  auto make = [](SsvType t, const double* const c[10], std::size_t i) {
    return t == SsvType::kPoint ? Ssv::point(vertex(c, i, 0), 0.0)
                                : Ssv::line(vertex(c, i, 0), vertex(c, i, 1), 0.0);
  };
  for (std::size_t i = 0; i < k.n; ++i) {
    if (k.o[1][i] != 0.0 || k.o[2][i] != 0.0 || k.o[3][i] != 0.0) continue;
    const Eigen::Vector3d n = detail::touching_direction(make(ta, k.a, i), make(tb, k.b, i));
    k.o[1][i] = n.x();
    k.o[2][i] = n.y();
    k.o[3][i] = n.z();
  }
}

// Point-triangle pairs with n_BA written as 0: touching cores and triangles without a plane
// (which the kernel leaves to this pass). Both are recomputed by the scalar distance() on
// radius-0 copies (neither the witnesses nor n_BA depend on the radii); the signed distance is
// then formed as make_ssv_distance() does.
void fix_point_triangle(const Args& k) {
  for (std::size_t i = 0; i < k.n; ++i) {
    if (k.o[1][i] != 0.0 || k.o[2][i] != 0.0 || k.o[3][i] != 0.0) continue;
    const SsvDistance d =
        distance(Ssv::point(vertex(k.a, i, 0), 0.0),
                 Ssv::triangle(vertex(k.b, i, 0), vertex(k.b, i, 1), vertex(k.b, i, 2), 0.0));
    k.o[0][i] = d.core_distance - k.a[6][i] - k.b[6][i];
    k.o[1][i] = d.n_BA.x();
    k.o[2][i] = d.n_BA.y();
    k.o[3][i] = d.n_BA.z();
    if (k.witnesses) {
      for (int j = 0; j < 3; ++j) {
        k.o[4 + j][i] = d.p_core_A[j];
        k.o[7 + j][i] = d.p_core_B[j];
      }
    }
  }
}

}  // namespace

const char* to_string(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kBaseline:
      return "baseline";
    case BatchIsa::kAvx2:
      return "avx2";
    case BatchIsa::kAvx512:
      return "avx512";
  }
  return "unknown";
}

bool batch_isa_supported(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kBaseline:
      return true;
#if HURDLE_BATCH_X86
    case BatchIsa::kAvx2:
      return __builtin_cpu_supports("avx2");
    case BatchIsa::kAvx512:
      return __builtin_cpu_supports("avx512f");
#endif
    default:
      return false;
  }
}

BatchIsa batch_isa() {
  static const BatchIsa best = batch_isa_supported(BatchIsa::kAvx512) ? BatchIsa::kAvx512
                               : batch_isa_supported(BatchIsa::kAvx2) ? BatchIsa::kAvx2
                                                                      : BatchIsa::kBaseline;
  return best;
}

void point_point_distances(const PointBatch& a, const PointBatch& b, const BatchOutput& out,
                           BatchIsa isa) {
  constexpr const char* kName = "point_point_distances";
  require_supported(kName, isa);
  Args k{};
  k.n = a.size();
  add_points(kName, "a.", a, k.n, k.a);
  add_points(kName, "b.", b, k.n, k.b);
  add_output(kName, out, k.n, k);
  if (kernels(isa).point_point(k) > 0) fix_touching(k, SsvType::kPoint, SsvType::kPoint);
}

void point_line_distances(const PointBatch& a, const LineBatch& b, const BatchOutput& out,
                          BatchIsa isa) {
  constexpr const char* kName = "point_line_distances";
  require_supported(kName, isa);
  Args k{};
  k.n = a.size();
  add_points(kName, "a.", a, k.n, k.a);
  add_lines(kName, "b.", b, k.n, k.b);
  add_output(kName, out, k.n, k);
  if (kernels(isa).point_line(k) > 0) fix_touching(k, SsvType::kPoint, SsvType::kLine);
}

void line_line_distances(const LineBatch& a, const LineBatch& b, const BatchOutput& out,
                         BatchIsa isa) {
  constexpr const char* kName = "line_line_distances";
  require_supported(kName, isa);
  Args k{};
  k.n = a.size();
  add_lines(kName, "a.", a, k.n, k.a);
  add_lines(kName, "b.", b, k.n, k.b);
  add_output(kName, out, k.n, k);
  if (kernels(isa).line_line(k) > 0) fix_touching(k, SsvType::kLine, SsvType::kLine);
}

void point_triangle_distances(const PointBatch& a, const TriangleBatch& b, const BatchOutput& out,
                              BatchIsa isa) {
  constexpr const char* kName = "point_triangle_distances";
  require_supported(kName, isa);
  Args k{};
  k.n = a.size();
  add_points(kName, "a.", a, k.n, k.a);
  add_triangles(kName, "b.", b, k.n, k.b);
  add_output(kName, out, k.n, k);
  if (kernels(isa).point_triangle(k) > 0) fix_point_triangle(k);
}

void point_point_distances(const PointBatch& a, const PointBatch& b, const BatchOutput& out) {
  point_point_distances(a, b, out, batch_isa());
}

void point_line_distances(const PointBatch& a, const LineBatch& b, const BatchOutput& out) {
  point_line_distances(a, b, out, batch_isa());
}

void line_line_distances(const LineBatch& a, const LineBatch& b, const BatchOutput& out) {
  line_line_distances(a, b, out, batch_isa());
}

void point_triangle_distances(const PointBatch& a, const TriangleBatch& b, const BatchOutput& out) {
  point_triangle_distances(a, b, out, batch_isa());
}

std::size_t batch_column_stride(std::size_t n) {
  std::size_t lines = (n + 7) / 8;
  if (lines % 2 == 0) ++lines;
  return 8 * lines;
}

namespace {
// Sizes `data` for `columns` columns `stride` doubles apart plus the slack to start the first
// on a 64-byte boundary (allocating only when it grows); returns the first column's offset.
std::size_t layout_columns(std::vector<double>& data, std::size_t columns, std::size_t stride) {
  data.resize(columns * stride + 7);
  const auto address = reinterpret_cast<std::uintptr_t>(data.data());
  return ((64 - address % 64) % 64) / sizeof(double);
}
}  // namespace

void SsvArrays::assign(SsvType type, std::span<const Ssv> ssvs) {
  for (std::size_t i = 0; i < ssvs.size(); ++i) {
    if (ssvs[i].type() != type) {
      throw std::invalid_argument("SsvArrays::assign: expected " + std::string(to_string(type)) +
                                  "-SSVs, got a " + to_string(ssvs[i].type()) + "-SSV at index " +
                                  std::to_string(i));
    }
  }
  type_ = type;
  size_ = ssvs.size();
  stride_ = batch_column_stride(size_);
  const bool triangle = type == SsvType::kTriangle;
  const int columns = triangle ? 10 : 7;
  first_ = layout_columns(data_, static_cast<std::size_t>(columns), stride_);
  double* c[10];
  for (int k = 0; k < columns; ++k) {
    c[k] = data_.data() + first_ + static_cast<std::size_t>(k) * stride_;
  }
  const bool line = type != SsvType::kPoint;
  for (std::size_t i = 0; i < size_; ++i) {
    const Ssv& s = ssvs[i];
    const Eigen::Vector3d& v0 = s.vertex(0);
    c[0][i] = v0.x();
    c[1][i] = v0.y();
    c[2][i] = v0.z();
    if (line) {
      const Eigen::Vector3d& v1 = s.vertex(1);
      c[3][i] = v1.x();
      c[4][i] = v1.y();
      c[5][i] = v1.z();
    }
    c[6][i] = s.radius();
    if (triangle) {
      const Eigen::Vector3d& v2 = s.vertex(2);
      c[7][i] = v2.x();
      c[8][i] = v2.y();
      c[9][i] = v2.z();
    }
  }
}

namespace {
std::logic_error wrong_type(const char* view, SsvType held) {
  return std::logic_error(std::string("SsvArrays::") + view + ": holds " + to_string(held) +
                          "-SSVs");
}
}  // namespace

std::span<const double> SsvArrays::column(int k) const {
  return {data_.data() + first_ + static_cast<std::size_t>(k) * stride_, size_};
}

PointBatch SsvArrays::points() const {
  if (type_ != SsvType::kPoint) throw wrong_type("points", type_);
  return {column(0), column(1), column(2), column(6)};
}

LineBatch SsvArrays::lines() const {
  if (type_ != SsvType::kLine) throw wrong_type("lines", type_);
  return {column(0), column(1), column(2), column(3), column(4), column(5), column(6)};
}

TriangleBatch SsvArrays::triangles() const {
  if (type_ != SsvType::kTriangle) throw wrong_type("triangles", type_);
  return {column(0), column(1), column(2), column(3), column(4),
          column(5), column(7), column(8), column(9), column(6)};
}

void BatchResults::resize(std::size_t n, bool witnesses) {
  size_ = n;
  witnesses_ = witnesses;
  stride_ = batch_column_stride(n);
  first_ = layout_columns(data_, witnesses ? 10 : 4, stride_);
}

BatchOutput BatchResults::view() {
  auto col = [&](int k) {
    return std::span<double>(data_.data() + first_ + static_cast<std::size_t>(k) * stride_, size_);
  };
  BatchOutput out{col(0), col(1), col(2), col(3)};
  if (witnesses_) {
    out.a_x = col(4);
    out.a_y = col(5);
    out.a_z = col(6);
    out.b_x = col(7);
    out.b_y = col(8);
    out.b_z = col(9);
  }
  return out;
}

}  // namespace hurdle::geometry
