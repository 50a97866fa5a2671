#pragma once

/// @file
/// Input validation shared by the modules' Options::validate().

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hurdle::geometry {

/// Throws std::invalid_argument "<owner>: <name> must be in [lo, hi], got <v>" unless v is finite
/// and within [lo, hi].
inline void check_in_range(const char* owner, const char* name, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << owner << ": " << name << " must be in [" << lo << ", " << hi << "], got " << v;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace hurdle::geometry
