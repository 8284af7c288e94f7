#pragma once
// Small fixed-size vectors for 2D (x, z) and 3D (x, y, z) grains.
// The last component is always the vertical one: index Vec<D>::Z == D - 1.
#include <cmath>
#include <type_traits>

namespace granseg {

template <int D>
struct Vec {
  static_assert(D == 2 || D == 3);
  static constexpr int Z = D - 1;  // index of the vertical component
  double c[D]{};

  constexpr double& operator[](int i) { return c[i]; }
  constexpr double operator[](int i) const { return c[i]; }
  constexpr double z() const { return c[Z]; }

  constexpr Vec& operator+=(const Vec& o) { for (int i = 0; i < D; ++i) c[i] += o.c[i]; return *this; }
  constexpr Vec& operator-=(const Vec& o) { for (int i = 0; i < D; ++i) c[i] -= o.c[i]; return *this; }
  constexpr Vec& operator*=(double s) { for (int i = 0; i < D; ++i) c[i] *= s; return *this; }
  friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
  friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
  friend constexpr Vec operator*(Vec a, double s) { return a *= s; }
  friend constexpr Vec operator*(double s, Vec a) { return a *= s; }
  friend constexpr Vec operator-(Vec a) { for (int i = 0; i < D; ++i) a.c[i] = -a.c[i]; return a; }
  friend constexpr bool operator==(const Vec&, const Vec&) = default;
};

using Vec2 = Vec<2>;
using Vec3 = Vec<3>;

template <int D>
constexpr double dot(const Vec<D>& a, const Vec<D>& b) {
  double s = 0;
  for (int i = 0; i < D; ++i) s += a.c[i] * b.c[i];
  return s;
}
// The same bits as dot(a, a), one addition fewer: dot's sum starts at +0, and +0 + x is
// x for every square x (only -0 would change, and no square is -0); the compiler may not
// drop that addition by itself (without -ffast-math it must keep +0 + -0 = +0).
template <int D>
constexpr double norm2(const Vec<D>& a) {
  double s = a.c[0] * a.c[0];
  for (int i = 1; i < D; ++i) s += a.c[i] * a.c[i];
  return s;
}
template <int D>
inline double norm(const Vec<D>& a) { return std::sqrt(norm2(a)); }

// Angular velocity / torque: a scalar in 2D (counter-clockwise positive with x right
// and z up), a vector in 3D.
template <int D>
using Spin = std::conditional_t<D == 2, double, Vec3>;

// w x a: the velocity of a point at offset a on a body spinning at w.
// 2D: w perp(a) with perp(a) = (-a_z, a_x).
constexpr Vec2 spin_cross(double w, const Vec2& a) { return Vec2{{-w * a[1], w * a[0]}}; }
constexpr Vec3 spin_cross(const Vec3& w, const Vec3& a) {
  return Vec3{{w[1] * a[2] - w[2] * a[1], w[2] * a[0] - w[0] * a[2], w[0] * a[1] - w[1] * a[0]}};
}
// a x b: a torque from a lever a and a force b (scalar in 2D).
constexpr double cross(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) { return spin_cross(a, b); }

inline double spin_norm2(double w) { return w * w; }
inline double spin_norm2(const Vec3& w) { return norm2(w); }

template <int D>
constexpr Vec<D> unit_z() { Vec<D> v{}; v.c[D - 1] = 1.0; return v; }

template <int D>
inline bool finite(const Vec<D>& a) {
  for (int i = 0; i < D; ++i) if (!std::isfinite(a.c[i])) return false;
  return true;
}
inline bool finite(double a) { return std::isfinite(a); }

}  // namespace granseg
