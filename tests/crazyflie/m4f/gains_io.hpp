#pragma once
// bioquad's [controller] gains as a flat list of floats, in the order of the schema's tables
// (bioquad/sim/schema_tables.hpp), then the loops' two divisors: the host recorder writes the crazyflie preset's
// gains (scale_gains(), the rule the preset uses) this way, and the host and M4F replays read them back into
// ControllerParams<float>. The schema's walk is generic in the struct it walks, so the same table serves
// ControllerParams<double> and ControllerParams<float>: no gain is written twice, none by hand.
#include <cstddef>

#include <bioquad/sim/schema_tables.hpp>

namespace cf_replay {

template <typename T> struct DoubleOf;
template <template <typename> class X, typename S> struct DoubleOf<X<S>> { using type = X<double>; };

/// Walks a parameter struct of any Scalar; `Op` sees every value as (float& slot-in-the-list, T& member).
template <typename Op> struct FlatWalk {
  Op op;
  float* list;
  std::size_t capacity;
  std::size_t n = 0;
  bool overflow = false;
  template <typename T> void one(T& x) {
    if (n >= capacity) {
      overflow = true;
      return;
    }
    op(list[n++], x);
  }
  template <typename K, typename T> void number(const K&, T& x) { one(x); }
  template <typename K, typename T> void vector(const K&, T& x) {
    for (int j = 0; j < int(x.size()); ++j) one(x[j]);
  }
  template <typename K, typename T> void flag(const K&, T& x) { one(x); }
  template <typename K, typename T, typename N> void choice(const K&, T& x, const N&) { one(x); }
  template <typename K, typename T> void count(const K&, T& x) { one(x); }
  template <typename K, typename T> void table(const K&, T& sub) {
    bioquad::sim::schema::Schema<typename DoubleOf<bioquad::sim::schema::Bare<T>>::type>::fields(*this, sub);
  }
};

struct Store {  // member -> list
  template <typename T> void operator()(float& slot, const T& x) const {
    if constexpr (std::is_enum_v<T>) slot = float(int(x));
    else slot = float(x);
  }
};
struct Load {  // list -> member
  template <typename T> void operator()(const float& slot, T& x) const {
    if constexpr (std::is_enum_v<T>) x = T(int(slot));
    else if constexpr (std::is_same_v<T, bool>) x = slot != 0.0f;
    else x = T(slot);
  }
};

/// Writes `p` into `list` (at most `capacity` floats); the number written, or 0 when it does not fit.
template <typename Scalar>
std::size_t store_gains(const bioquad::ControllerParams<Scalar>& p, float* list, std::size_t capacity) {
  bioquad::ControllerParams<Scalar> copy = p;
  FlatWalk<Store> w{Store{}, list, capacity};
  bioquad::sim::schema::Schema<bioquad::ControllerParams<double>>::fields(w, copy);
  w.one(copy.loops.position);
  w.one(copy.loops.attitude);
  return w.overflow ? 0 : w.n;
}

/// Reads `p` from `list` of `n` floats; false unless exactly `n` were read.
template <typename Scalar> bool load_gains(const float* list, std::size_t n, bioquad::ControllerParams<Scalar>& p) {
  FlatWalk<Load> w{Load{}, const_cast<float*>(list), n};
  bioquad::sim::schema::Schema<bioquad::ControllerParams<double>>::fields(w, p);
  w.one(p.loops.position);
  w.one(p.loops.attitude);
  return !w.overflow && w.n == n;
}

}  // namespace cf_replay
