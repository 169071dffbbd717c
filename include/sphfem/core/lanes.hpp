#pragma once
/// \file
/// Fixed-width groups of scalars ("lanes") for the pair loops: `Lanes<Scalar, W>` is
/// a GCC/Clang vector of W scalars (the scalar itself for W = 1), and the few
/// operations the pair terms need are written once for both: `splat`, `select`,
/// `lane_min`, `lane_max`, `lane_sqrt`, gathers by index, loads and stores. Every
/// operation is the IEEE operation of each lane, so a pair term evaluated on lanes
/// gives the bits of the same term evaluated on each scalar.
///
/// The width follows the compiler's target: 16-byte vectors with SSE2 or NEON (the
/// x86-64 and AArch64 baselines), 32-byte ones with AVX; `native_lanes<Scalar>` is 1
/// (plain scalar code) on other compilers and targets.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#if defined(__GNUC__) && defined(__SSE2__)
#include <immintrin.h>
#elif defined(__GNUC__) && defined(__ARM_NEON) && defined(__aarch64__)
#include <arm_neon.h>
#endif

namespace sphfem {

namespace detail {
#if defined(__GNUC__) && (defined(__AVX__))
inline constexpr int simd_bytes = 32;
#elif defined(__GNUC__) && (defined(__SSE2__) || (defined(__ARM_NEON) && defined(__aarch64__)))
inline constexpr int simd_bytes = 16;
#else
inline constexpr int simd_bytes = 0;
#endif

template <class Scalar, int W>
struct LaneType {
#if defined(__GNUC__)
  typedef Scalar type __attribute__((vector_size(W * sizeof(Scalar))));
#endif
};
template <class Scalar>
struct LaneType<Scalar, 1> {
  using type = Scalar;
};

template <class T>
struct LaneCount {
  static constexpr int value = 1;
};
template <class T>
  requires(!std::is_class_v<T> && !std::is_array_v<T> && !std::is_pointer_v<T> && requires(T v) { v[0]; })
struct LaneCount<T> {
  static constexpr int value = static_cast<int>(sizeof(T) / sizeof(std::remove_cvref_t<decltype(std::declval<T>()[0])>));
};
}  // namespace detail

/// W lanes of `Scalar` (W a power of two; W = 1 is `Scalar` itself).
template <class Scalar, int W>
using Lanes = typename detail::LaneType<Scalar, W>::type;

/// Lanes per group on the compiler's target: 16 or 32 bytes of scalars, or 1.
template <class Scalar>
inline constexpr int native_lanes = detail::simd_bytes > 0 ? detail::simd_bytes / static_cast<int>(sizeof(Scalar)) : 1;

/// Number of lanes of `T` (1 for a scalar).
template <class T>
inline constexpr int lane_count = detail::LaneCount<T>::value;

/// `T` is `Scalar` or lanes of it.
template <class T, class Scalar>
concept LanesOf = std::is_same_v<T, Scalar> || std::is_same_v<T, Lanes<Scalar, lane_count<T>>>;

/// The comparison result of `T` (`bool` for a scalar, an integer mask vector for lanes).
template <class T>
using LaneMask = decltype(T{} < T{});

/// Every lane equal to x.
template <class T, class Scalar>
[[nodiscard]] inline T splat(Scalar x) {
  if constexpr (lane_count<T> == 1) {
    return static_cast<T>(x);
  } else {
    T v;
    for (int l = 0; l < lane_count<T>; ++l) v[l] = x;
    return v;
  }
}

/// Lane by lane `m ? a : b` (no branch for lanes).
template <class T>
[[nodiscard]] inline T select(LaneMask<T> m, T a, T b) {
  return m ? a : b;
}

/// Lane by lane `std::min(a, b)`, i.e. `b < a ? b : a` (the same bits, signed zeros included).
template <class T>
[[nodiscard]] inline T lane_min(T a, T b) {
  return select<T>(b < a, b, a);
}

/// Lane by lane `std::max(a, b)`, i.e. `a < b ? b : a`.
template <class T>
[[nodiscard]] inline T lane_max(T a, T b) {
  return select<T>(a < b, b, a);
}

/// Lane by lane square root (correctly rounded, as `std::sqrt`); for lanes the
/// target's vector instruction (a loop of `std::sqrt` would keep errno's branch and
/// stay scalar).
template <class T>
[[nodiscard]] inline T lane_sqrt(T x) {
  if constexpr (lane_count<T> == 1) {
    return std::sqrt(x);
  } else {
    using Scalar = std::remove_cvref_t<decltype(x[0])>;
    constexpr int bytes = static_cast<int>(sizeof(T));
    [[maybe_unused]] constexpr bool is_double = std::is_same_v<Scalar, double>;
#if defined(__GNUC__) && defined(__SSE2__)
#if defined(__AVX__)
    if constexpr (bytes == 32) {
      if constexpr (is_double) return reinterpret_cast<T>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x)));
      else return reinterpret_cast<T>(_mm256_sqrt_ps(reinterpret_cast<__m256>(x)));
    }
#endif
    if constexpr (bytes == 16) {
      if constexpr (is_double) return reinterpret_cast<T>(_mm_sqrt_pd(reinterpret_cast<__m128d>(x)));
      else return reinterpret_cast<T>(_mm_sqrt_ps(reinterpret_cast<__m128>(x)));
    }
#elif defined(__GNUC__) && defined(__ARM_NEON) && defined(__aarch64__)
    if constexpr (bytes == 16) {
      if constexpr (is_double) return reinterpret_cast<T>(vsqrtq_f64(reinterpret_cast<float64x2_t>(x)));
      else return reinterpret_cast<T>(vsqrtq_f32(reinterpret_cast<float32x4_t>(x)));
    }
#endif
    T r;
    for (int l = 0; l < lane_count<T>; ++l) r[l] = std::sqrt(x[l]);
    return r;
  }
}

/// Lane l of the mask m, as a bool.
template <class M>
[[nodiscard]] inline bool lane_bit(const M& m, int l) {
  if constexpr (std::is_same_v<M, bool>) {
    (void)l;
    return m;
  } else {
    return m[l] != 0;
  }
}

/// `p[id[0]], ..., p[id[W-1]]`.
template <class T, class Scalar>
[[nodiscard]] inline T gather(const Scalar* p, const std::int32_t* id) {
  if constexpr (lane_count<T> == 1) {
    return p[*id];
  } else {
    T v;
    for (int l = 0; l < lane_count<T>; ++l) v[l] = p[id[l]];
    return v;
  }
}

/// `p[0], ..., p[W-1]` (any alignment).
template <class T, class Scalar>
[[nodiscard]] inline T load(const Scalar* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

/// Writes the W lanes of v to `p[0], ..., p[W-1]` (any alignment).
template <class T, class Scalar>
inline void store(const T& v, Scalar* p) {
  std::memcpy(p, &v, sizeof(T));
}

}  // namespace sphfem
