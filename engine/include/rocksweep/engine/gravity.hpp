#pragma once
// Gravity in the engine's frame (docs/MODEL.md §8, "Slope"). A tilted ground (`ground.slope_deg`)
// is simulated by keeping the plane at z = ground.z_m and turning gravity instead: the slope frame
// has z along the surface normal and x downslope, so g = g (sin theta, 0, -cos theta). For an
// infinite plane this is the same motion as a tilted plane under vertical gravity, and every
// ground kernel (sphere and polyhedral contact, free flight to the plane, virtual unloading,
// fragment placement) stays as it is. Flat ground (theta = 0) takes the exact expressions of the
// untilted engine, so its results are bit-identical.
#include <cmath>
#include <numbers>

#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

struct Gravity {
  double g_m_s2 = 0.0;  // magnitude
  double cos_slope = 1.0, sin_slope = 0.0;

  Gravity() = default;
  // Flat ground: gravity along -z (implicit: a magnitude is a flat gravity).
  Gravity(double g) : g_m_s2(g) {}  // NOLINT(google-explicit-constructor)
  static Gravity onSlope(double g, double slope_deg) {
    Gravity out(g);
    if (slope_deg != 0.0) {
      const double theta = slope_deg * std::numbers::pi / 180.0;
      out.cos_slope = std::cos(theta);
      out.sin_slope = std::sin(theta);
    }
    return out;
  }

  bool tilted() const { return sin_slope != 0.0; }
  // The acceleration vector in the slope frame, m/s^2.
  Vec3 vector_m_s2() const { return tilted() ? Vec3(g_m_s2 * sin_slope, 0.0, -g_m_s2 * cos_slope) : Vec3(0.0, 0.0, -g_m_s2); }
  // Its component into the plane (-z), m/s^2: what the normal motion (a fall onto the plane, a bounce) feels.
  double normal_m_s2() const { return tilted() ? g_m_s2 * cos_slope : g_m_s2; }
  // Height against gravity of point x above the reference plane z = z_ref through the origin's
  // normal: the potential energy per unit mass is g * height. Flat: x.z() - z_ref exactly.
  double height_m(const Vec3& x, double z_ref) const {
    return tilted() ? cos_slope * (x.z() - z_ref) - sin_slope * x.x() : x.z() - z_ref;
  }
  // The rise of a displacement d against gravity (flat: d.z() exactly).
  double rise_m(const Vec3& d) const { return tilted() ? cos_slope * d.z() - sin_slope * d.x() : d.z(); }
};

}  // namespace rocksweep::engine
