// Field tables between rgbdflow payload types and the IDL types of schemas/msgs (internal).
//
// One table per pair names each member once, with the IDL member it goes to:
//   DDS_TABLE(PointCloud, msgs::PointCloud, DDS_SAME(frame), DDS_FIELD(points, xyz), ...);
// kFields<P, Idl>.to(p, idl) fills the IDL sample, .from(idl, p) rebuilds the payload.
// convert() converts a member by its types, either way: equal or assignable types are
// assigned, numbers cast, vectors element by element (through the element pair's own
// table, if it has one), fixed-size elements (Eigen vectors, std::array) packed into a
// flat sequence and back, Isometry3d <-> Transform3 (qw >= 0), NodeState -> its name.
// A misspelt member on either side is a compile error.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/graph/metrics.hpp"
#include "rgbdflow_msgs/Common.h"

// Entries of a table. In each, `p` is the payload, `m` the IDL sample; `payload_member`
// may be a member expression (`dims_mm.x()`), `idl_member` a chain (`color().camera`).
#define DDS_FIELD(payload_member, idl_member) \
  [](auto op, auto& p, auto& m) { op(p.payload_member, m.idl_member()); }
#define DDS_SAME(member) DDS_FIELD(member, member)
/// wire = payload * factor (e.g. millimetres -> metres: 1e-3); back: wire * (1 / factor).
#define DDS_SCALED(payload_member, idl_member, factor) \
  [](auto op, auto& p, auto& m) { op.scaled(p.payload_member, m.idl_member(), factor); }
/// std::optional member <-> a `has_...` flag and the value.
#define DDS_OPTIONAL(payload_member, idl_has, idl_member) \
  [](auto op, auto& p, auto& m) { op.optional(p.payload_member, m.idl_has(), m.idl_member()); }
/// Published only: the IDL member is computed from the payload `p`.
#define DDS_OUT(idl_member, ...)                                       \
  [](auto op, [[maybe_unused]] auto& p, [[maybe_unused]] auto& m) {    \
    if constexpr (decltype(op)::kOut) op(__VA_ARGS__, m.idl_member()); \
  }
/// Subscribed only: the payload member is computed from the IDL sample `m`.
#define DDS_IN(payload_member, ...)                                    \
  [](auto op, [[maybe_unused]] auto& p, [[maybe_unused]] auto& m) {    \
    if constexpr (!decltype(op)::kOut) p.payload_member = __VA_ARGS__; \
  }
/// The table of a pair: `DDS_TABLE(Payload, msgs::Idl, entries...);`
#define DDS_TABLE(Payload, Idl, ...) \
  template <>                        \
  inline constexpr auto kFields<Payload, Idl> = fields(__VA_ARGS__)

namespace rgbdflow::dds {

/// A table: its entries in order. A table is an entry too (a table shared by two
/// payload types whose member names agree, extended per side).
template <class... Entry>
struct Fields {
  template <class Op, class P, class Idl>
  void operator()(Op op, P& p, Idl& m) const {
    (Entry{}(op, p, m), ...);
  }
  template <class P, class Idl>
  static void to(const P& p, Idl& m);
  template <class P, class Idl>
  static void from(const Idl& m, P& p);
};
template <class... Entry>
constexpr Fields<Entry...> fields(Entry...) {
  return {};
}

/// The table of a payload / IDL pair; none unless specialised.
template <class P, class Idl>
inline constexpr std::nullptr_t kFields = nullptr;

/// Quaternions leave with qw >= 0 (the hemisphere trajectory.txt uses), so that
/// consecutive poses of a smooth motion are continuous for a consumer that
/// interpolates or plots their components. q and -q are the same rotation.
inline void convert(const Eigen::Isometry3d& T, msgs::Transform3& out) {
  Eigen::Quaterniond q(T.rotation());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  out.translation({T.translation().x(), T.translation().y(), T.translation().z()});
  out.rotation_xyzw({q.x(), q.y(), q.z(), q.w()});
}

inline void convert(const msgs::Transform3& in, Eigen::Isometry3d& T) {
  const auto& r = in.rotation_xyzw();
  Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(in.translation()[0], in.translation()[1], in.translation()[2]);
}

inline void convert(NodeState s, std::string& out) { out = node_state_name(s); }

namespace detail {
template <class T>
inline constexpr bool kVector = false;
template <class T, class A>
inline constexpr bool kVector<std::vector<T, A>> = true;
/// Scalars in a fixed-size element, 0 for other types.
template <class T>
inline constexpr int kWidth = 0;
template <class S, int N, int O, int R, int C>
inline constexpr int kWidth<Eigen::Matrix<S, N, 1, O, R, C>> = N;
template <class S, std::size_t N>
inline constexpr int kWidth<std::array<S, N>> = static_cast<int>(N);
template <class A, class B>
inline constexpr bool kMapped = !std::is_same_v<std::remove_cv_t<decltype(kFields<A, B>)>, std::nullptr_t>;
}  // namespace detail

template <class From, class To>
void convert(const From& x, To& y) {
  if constexpr (detail::kMapped<From, To>) {
    kFields<From, To>.to(x, y);
  } else if constexpr (detail::kMapped<To, From>) {
    kFields<To, From>.from(x, y);
  } else if constexpr (std::is_arithmetic_v<From> && std::is_arithmetic_v<To>) {
    y = static_cast<To>(x);
  } else if constexpr (std::is_assignable_v<To&, const From&>) {
    y = x;
  } else if constexpr (detail::kVector<From> && detail::kVector<To>) {
    using X = typename From::value_type;
    using Y = typename To::value_type;
    if constexpr (constexpr int n = detail::kWidth<X>; n > 0 && std::is_arithmetic_v<Y>) {  // pack
      y.resize(x.size() * n);
      for (std::size_t i = 0; i < x.size(); ++i)
        for (int k = 0; k < n; ++k) y[n * i + k] = static_cast<Y>(x[i][k]);
    } else if constexpr (constexpr int w = detail::kWidth<Y>; w > 0 && std::is_arithmetic_v<X>) {  // unpack
      y.resize(x.size() / w);
      for (std::size_t i = 0; i < y.size(); ++i)
        for (int k = 0; k < w; ++k)
          y[i][k] = static_cast<std::remove_cvref_t<decltype(y[i][k])>>(x[w * i + k]);
    } else {
      y.resize(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) convert(x[i], y[i]);
    }
  } else {
    static_assert(detail::kWidth<From> > 0 && detail::kWidth<From> == detail::kWidth<To>, "no conversion");
    for (int k = 0; k < detail::kWidth<From>; ++k) y[k] = x[k];
  }
}

namespace detail {
/// What an entry does: kOut, payload -> IDL sample; else IDL sample -> payload.
template <bool kOutward>
struct Op {
  static constexpr bool kOut = kOutward;
  template <class A, class B>
  void operator()(A&& a, B&& b) const {
    if constexpr (kOut)
      convert(a, b);
    else
      convert(b, a);
  }
  template <class A, class B>
  void scaled(A&& a, B&& b, double factor) const {
    if constexpr (kOut)
      b = static_cast<std::remove_cvref_t<B>>(a * factor);
    else
      a = static_cast<std::remove_cvref_t<A>>(b * (1.0 / factor));
  }
  template <class A, class Has, class B>
  void optional(A&& a, Has&& has, B&& b) const {
    if constexpr (kOut) {
      has = a.has_value();
      if (a) convert(*a, b);
    } else {
      a.reset();
      if (has) convert(b, a.emplace());
    }
  }
};
}  // namespace detail

template <class... Entry>
template <class P, class Idl>
void Fields<Entry...>::to(const P& p, Idl& m) {
  Fields{}(detail::Op<true>{}, p, m);
}

template <class... Entry>
template <class P, class Idl>
void Fields<Entry...>::from(const Idl& m, P& p) {
  Fields{}(detail::Op<false>{}, p, m);
}

}  // namespace rgbdflow::dds
