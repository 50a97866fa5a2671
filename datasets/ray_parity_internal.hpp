#pragma once

// Internal to the datasets module: included by its .cpp files only (it needs Embree's header),
// never by a public header.

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace hurdle::datasets::internal {

/// Whether p lies inside the closed mesh of `scene` (one obstacle's BVH): the parity of the
/// crossings of a ray from p in a direction off every axis (so that it grazes no edge of an
/// axis-aligned mesh), each hit stepped past.
inline bool inside_by_ray_parity(RTCScene scene, const Eigen::Vector3d& p) {
  static const Eigen::Vector3d d = Eigen::Vector3d(0.5381, 0.6017, 0.5903).normalized();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  int crossings = 0;
  float tnear = 0.0f;
  for (int guard = 0; guard < 100000; ++guard) {
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(p.x());
    rh.ray.org_y = static_cast<float>(p.y());
    rh.ray.org_z = static_cast<float>(p.z());
    rh.ray.dir_x = static_cast<float>(d.x());
    rh.ray.dir_y = static_cast<float>(d.y());
    rh.ray.dir_z = static_cast<float>(d.z());
    rh.ray.tnear = tnear;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
    ++crossings;
    tnear = std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity()) + 1e-6f;
  }
  return crossings % 2 == 1;
}

}  // namespace hurdle::datasets::internal
