#pragma once
// Number types of lotus: every equation is a template on T, compiled for `double` (one trajectory)
// and for a SIMD lane type (several trajectories, one per lane). Branches become masks: write
// `select(mask, a, b)` instead of `if`. This header is the only place that knows what a lane is.
#include <cmath>
#include <cstddef>
#include <experimental/simd>

namespace lotus {

namespace stdx = std::experimental;

/// The native SIMD width of doubles on the build target (4 on AVX2).
using dvec = stdx::native_simd<double>;
/// A SIMD pack of exactly W doubles (for width-independence tests).
template <int W>
using dlanes = stdx::fixed_size_simd<double, W>;

template <class T>
struct lane_traits;

template <>
struct lane_traits<double> {
  static constexpr int width = 1;
  using mask = bool;
};

template <class Abi>
struct lane_traits<stdx::simd<double, Abi>> {
  static constexpr int width = static_cast<int>(stdx::simd_size_v<double, Abi>);
  using mask = stdx::simd_mask<double, Abi>;
};

template <class T>
inline constexpr int width_v = lane_traits<T>::width;
template <class T>
using mask_t = typename lane_traits<T>::mask;
template <class T>
inline constexpr bool is_scalar_v = (width_v<T> == 1);

// ---- masks --------------------------------------------------------------------------------
inline double select(bool m, double a, double b) { return m ? a : b; }
// (always_inline: GCC 12 otherwise keeps these one-instruction wrappers as calls in large
// functions - callgrind showed select, min and max as ~6 % of a held-control transfer.)
template <class Abi>
[[gnu::always_inline]] inline stdx::simd<double, Abi> select(const stdx::simd_mask<double, Abi>& m,
                                                             const stdx::simd<double, Abi>& a,
                                                             const stdx::simd<double, Abi>& b) {
  stdx::simd<double, Abi> r = b;
  stdx::where(m, r) = a;
  return r;
}
template <class Abi>
[[gnu::always_inline]] inline stdx::simd<double, Abi> select(const stdx::simd_mask<double, Abi>& m, double a,
                                      const stdx::simd<double, Abi>& b) {
  return select(m, stdx::simd<double, Abi>(a), b);
}
template <class Abi>
[[gnu::always_inline]] inline stdx::simd<double, Abi> select(const stdx::simd_mask<double, Abi>& m,
                                                             const stdx::simd<double, Abi>& a, double b) {
  return select(m, a, stdx::simd<double, Abi>(b));
}

inline bool any(bool m) { return m; }
inline bool all(bool m) { return m; }
inline bool none(bool m) { return !m; }
template <class Abi>
inline bool any(const stdx::simd_mask<double, Abi>& m) { return stdx::any_of(m); }
template <class Abi>
inline bool all(const stdx::simd_mask<double, Abi>& m) { return stdx::all_of(m); }
template <class Abi>
inline bool none(const stdx::simd_mask<double, Abi>& m) { return stdx::none_of(m); }

// ---- lane access (outside the hot path: setup, events, results) ---------------------------
inline double lane(double x, int) { return x; }
inline bool lane(bool m, int) { return m; }
inline void set_lane(double& x, int, double v) { x = v; }
inline void set_lane(bool& m, int, bool v) { m = v; }
template <class Abi>
inline double lane(const stdx::simd<double, Abi>& x, int l) { return x[l]; }
template <class Abi>
inline bool lane(const stdx::simd_mask<double, Abi>& m, int l) { return m[l]; }
template <class Abi>
inline void set_lane(stdx::simd<double, Abi>& x, int l, double v) { x[l] = v; }
template <class Abi>
inline void set_lane(stdx::simd_mask<double, Abi>& m, int l, bool v) { m[l] = v; }

/// true where x is finite (not NaN, not infinite).
inline bool is_finite(double x) { return std::isfinite(x); }
template <class Abi>
inline stdx::simd_mask<double, Abi> is_finite(const stdx::simd<double, Abi>& x) {
  return stdx::isfinite(x);
}

// ---- math: unqualified-looking calls that resolve for double and for SIMD lanes ------------
namespace lm {
using std::abs;
using std::acos;
using std::asin;
using std::atan;
using std::atan2;
using std::cbrt;
using std::copysign;
using std::cos;
using std::cosh;
using std::exp;
using std::fabs;
using std::floor;
using std::fmod;
using std::hypot;
using std::log;
using std::pow;
using std::sin;
using std::sinh;
using std::sqrt;
using std::tan;
using std::tanh;
using stdx::abs;
using stdx::acos;
using stdx::asin;
using stdx::atan;
using stdx::atan2;
using stdx::cbrt;
using stdx::copysign;
using stdx::cosh;
using stdx::exp;
using stdx::fabs;
using stdx::floor;
using stdx::fmod;
using stdx::log;
using stdx::pow;
using stdx::sinh;
using stdx::sqrt;
using stdx::tan;
using stdx::tanh;

// libstdc++'s vectorised stdx::sin and stdx::cos differ from glibc's std::sin/std::cos by 1 ulp
// on about a quarter of arguments, and stdx::hypot likewise (measured with 800,000 lanes in
// [-3.2, 3.2]); every other function used here agrees bit for bit (pow, asin, acos, atan, atan2,
// exp, log, tan, sinh, cosh, cbrt, sqrt, floor, fmod: checked on 400,000 random lanes each). Since
// a SIMD lane must give exactly the result of a scalar run, sin, cos and hypot are evaluated lane
// by lane with the scalar functions. (A shared vectorisable polynomial for both would be faster;
// the batch engine measures whether it pays.)
template <class Abi>
inline stdx::simd<double, Abi> sin(const stdx::simd<double, Abi>& x) {
  return stdx::simd<double, Abi>([&](auto l) { return std::sin(static_cast<double>(x[l])); });
}
template <class Abi>
inline stdx::simd<double, Abi> cos(const stdx::simd<double, Abi>& x) {
  return stdx::simd<double, Abi>([&](auto l) { return std::cos(static_cast<double>(x[l])); });
}
template <class Abi>
inline stdx::simd<double, Abi> hypot(const stdx::simd<double, Abi>& x, const stdx::simd<double, Abi>& y) {
  return stdx::simd<double, Abi>(
      [&](auto l) { return std::hypot(static_cast<double>(x[l]), static_cast<double>(y[l])); });
}

inline double min(double a, double b) { return a < b ? a : b; }
inline double max(double a, double b) { return a > b ? a : b; }
template <class Abi>
[[gnu::always_inline]] inline stdx::simd<double, Abi> min(const stdx::simd<double, Abi>& a,
                                   const stdx::simd<double, Abi>& b) {
  return stdx::min(a, b);
}
template <class Abi>
[[gnu::always_inline]] inline stdx::simd<double, Abi> max(const stdx::simd<double, Abi>& a,
                                   const stdx::simd<double, Abi>& b) {
  return stdx::max(a, b);
}
template <class T>
inline T clamp(const T& x, const T& lo, const T& hi) {
  return min(max(x, lo), hi);
}
/// x*x, spelled once.
template <class T>
inline T sq(const T& x) {
  return x * x;
}
}  // namespace lm

}  // namespace lotus
