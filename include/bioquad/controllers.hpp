#pragma once
/// @file controllers.hpp
/// The list of pairs (docs/architecture.md): every controller bioquad flies, an outer law with an attitude
/// law, each with its stable name (the simulator's --controller values). The run-time choice by name
/// (Controller<Scalar>, the simulator, Python), the names and the kinds are all generated from this one
/// list; adding a law is its header, its schema table and its line here.

#include <cstddef>
#include <cstring>
#include <variant>

#include <bioquad/cascade.hpp>
#include <bioquad/laws/backstepping.hpp>
#include <bioquad/laws/bio_integral.hpp>
#include <bioquad/laws/geometric.hpp>
#include <bioquad/laws/indi.hpp>
#include <bioquad/laws/px4.hpp>
#include <bioquad/laws/sliding_mode.hpp>

namespace bioquad {

/// What turns the outer loop's thrust vector or angle commands into a torque.
enum class AttitudeLaw {
  euler_angle_loop,  ///< [P]: the angle loop (paper-notes C6), then the rate law ControllerKind::rate
  geometric,         ///< "lee": Lee et al. 2010 Eq. (10)-(16) on SO(3), attitude and rate in one law
  px4,               ///< "px4": quaternion attitude P ([B], tilt before yaw), then the PX4 rate PID
  indi,              ///< "indi": attitude P on SO(3), then INDI of the rate loop (Smeur et al. 2016)
};

/// Every law's parameters: what a scenario sets (its schema tables) and a run-time Controller holds.
/// `model` is the controller's model of the vehicle (it may differ from the simulated plant's parameters
/// to study mismatch). Each law reads its own tables only (its params_of()).
template <typename Scalar> struct ControllerParams {
  VehicleParams<Scalar> model;
  PositionParams<Scalar> position;                     ///< cb, bb, and bbi's backstepping part
  AngleParams<Scalar> angle;                           ///< [P]'s attitude path
  RateParams<Scalar> rate;                             ///< [P]'s rate laws
  BioIntegralParams<Scalar> bio_integral;              ///< bbi's disturbance integral (C15)
  GeometricPositionParams<Scalar> geometric_position;  ///< lee
  GeometricAttitudeParams<Scalar> geometric_attitude;  ///< lee
  Px4PositionParams<Scalar> px4_position;              ///< px4
  Px4AttitudeParams<Scalar> px4_attitude;              ///< px4
  Px4RateParams<Scalar> px4_rate;                      ///< px4
  IndiParams<Scalar> indi;                             ///< *-indi
  LoopDivisors loops;
};

/// A controller pair, e.g. {bio_backstepping, bio_sliding_mode} = "bb-bsmc". The rate law only counts
/// with [P]'s attitude path (AttitudeLaw::euler_angle_loop): the other attitude laws bring their own.
struct ControllerKind {
  PositionLaw position = PositionLaw::bio_backstepping;
  RateLaw rate = RateLaw::bio_sliding_mode;
  AttitudeLaw attitude = AttitudeLaw::euler_angle_loop;
  friend constexpr bool operator==(ControllerKind a, ControllerKind b) noexcept {
    return a.position == b.position && a.attitude == b.attitude &&
           (a.attitude != AttitudeLaw::euler_angle_loop || a.rate == b.rate);
  }
};

namespace detail {
/// A pair's name: "<outer>-<attitude>", or a law's own name alone for its own pair ("lee", "px4").
struct PairName {
  char text[16] = {};
};
constexpr bool same_text(const char* a, const char* b) noexcept {
  for (; *a != '\0' && *a == *b; ++a, ++b) {}
  return *a == *b;
}
constexpr PairName pair_name(const char* outer, const char* attitude) noexcept {
  PairName n;
  std::size_t i = 0;
  for (const char* c = outer; *c != '\0' && i < sizeof(n.text) - 1; ++c) n.text[i++] = *c;
  if (same_text(outer, attitude)) return n;
  if (i < sizeof(n.text) - 1) n.text[i++] = '-';
  for (const char* c = attitude; *c != '\0' && i < sizeof(n.text) - 1; ++c) n.text[i++] = *c;
  return n;
}
}  // namespace detail

/// One line of the list: an outer law, an attitude law and the attitude path's kind.
template <class Outer, class Attitude, AttitudeLaw Kind> struct Pair {
  template <bool PerLoop> using cascade = Cascade<Outer, Attitude, PerLoop>;
  static constexpr ControllerKind kind{Outer::position_law, Attitude::rate_law, Kind};
  static constexpr detail::PairName name = detail::pair_name(Outer::name, Attitude::name);
};
template <class... Pairs> struct PairList { static constexpr std::size_t size = sizeof...(Pairs); };

/// THE LIST OF PAIRS. Its order is the order of controller_kinds (and of --list, campaigns, replays).
template <typename S>
using ControllerPairs = PairList<
    Pair<Backstepping<S, PositionLaw::conventional_backstepping>, SlidingMode<S, RateLaw::sliding_mode_sign>,
         AttitudeLaw::euler_angle_loop>,
    Pair<Backstepping<S, PositionLaw::conventional_backstepping>, SlidingMode<S, RateLaw::sliding_mode_saturation>,
         AttitudeLaw::euler_angle_loop>,
    Pair<Backstepping<S, PositionLaw::conventional_backstepping>, SlidingMode<S, RateLaw::bio_sliding_mode>,
         AttitudeLaw::euler_angle_loop>,
    Pair<Backstepping<S, PositionLaw::bio_backstepping>, SlidingMode<S, RateLaw::sliding_mode_sign>,
         AttitudeLaw::euler_angle_loop>,
    Pair<Backstepping<S, PositionLaw::bio_backstepping>, SlidingMode<S, RateLaw::sliding_mode_saturation>,
         AttitudeLaw::euler_angle_loop>,
    Pair<Backstepping<S, PositionLaw::bio_backstepping>, SlidingMode<S, RateLaw::bio_sliding_mode>,
         AttitudeLaw::euler_angle_loop>,
    // firmware-rate variant of BSMC (DEVIATION, docs/paper-notes.md C14): smooth at 500 Hz and 1 kHz
    Pair<Backstepping<S, PositionLaw::conventional_backstepping>, SlidingMode<S, RateLaw::bio_sliding_mode_firmware>,
         AttitudeLaw::euler_angle_loop>,
    Pair<Backstepping<S, PositionLaw::bio_backstepping>, SlidingMode<S, RateLaw::bio_sliding_mode_firmware>,
         AttitudeLaw::euler_angle_loop>,
    // controllers that fly today (docs/controllers.md)
    Pair<GeometricPosition<S>, GeometricAttitude<S>, AttitudeLaw::geometric>,
    Pair<Px4Position<S>, Px4Attitude<S>, AttitudeLaw::px4>,
    // bio-inspired backstepping with bounded integral action (DEVIATION, paper-notes C15), with every
    // attitude law that has a command-rate feed-forward (the PX4 attitude P has none: docs/controllers.md)
    Pair<BioIntegralBackstepping<S>, SlidingMode<S, RateLaw::sliding_mode_sign>, AttitudeLaw::euler_angle_loop>,
    Pair<BioIntegralBackstepping<S>, SlidingMode<S, RateLaw::sliding_mode_saturation>, AttitudeLaw::euler_angle_loop>,
    Pair<BioIntegralBackstepping<S>, SlidingMode<S, RateLaw::bio_sliding_mode>, AttitudeLaw::euler_angle_loop>,
    Pair<BioIntegralBackstepping<S>, SlidingMode<S, RateLaw::bio_sliding_mode_firmware>, AttitudeLaw::euler_angle_loop>,
    Pair<BioIntegralBackstepping<S>, GeometricAttitude<S>, AttitudeLaw::geometric>,
    // [P]'s outer loops on SO(3)
    Pair<Backstepping<S, PositionLaw::conventional_backstepping>, GeometricAttitude<S>, AttitudeLaw::geometric>,
    Pair<Backstepping<S, PositionLaw::bio_backstepping>, GeometricAttitude<S>, AttitudeLaw::geometric>,
    // incremental nonlinear dynamic inversion of the rate loop (Smeur et al. 2016, paper-notes C20), with the
    // outer loops that need no command-rate feed-forward (it has none, as the PX4 attitude P)
    Pair<GeometricPosition<S>, Indi<S>, AttitudeLaw::indi>, Pair<Px4Position<S>, Indi<S>, AttitudeLaw::indi>>;

/// Every pair with its stable name, generated from the list.
struct NamedControllerKind {
  const char* name;
  ControllerKind kind;
};
namespace detail {
template <std::size_t N> struct NamedKinds {
  NamedControllerKind entries[N];
  constexpr const NamedControllerKind* begin() const noexcept { return entries; }
  constexpr const NamedControllerKind* end() const noexcept { return entries + N; }
  constexpr const NamedControllerKind& operator[](std::size_t i) const noexcept { return entries[i]; }
  static constexpr std::size_t size() noexcept { return N; }
};
template <class... P> constexpr NamedKinds<sizeof...(P)> named_kinds(PairList<P...>) noexcept {
  return {{{P::name.text, P::kind}...}};
}
}  // namespace detail
inline constexpr auto controller_kinds = detail::named_kinds(ControllerPairs<float>{});

/// Look a pair up by name; false (out untouched) for an unknown name.
inline bool parse_controller_kind(const char* name, ControllerKind& out) noexcept {
  if (name == nullptr) return false;
  for (const auto& k : controller_kinds) {
    if (std::strcmp(k.name, name) == 0) {
      out = k.kind;
      return true;
    }
  }
  return false;
}
inline const char* controller_name(ControllerKind kind) noexcept {
  for (const auto& k : controller_kinds)
    if (k.kind == kind) return k.name;
  return "unknown";
}

namespace detail {
template <class List, bool PerLoop> struct CascadeVariant;
template <class... P, bool PerLoop> struct CascadeVariant<PairList<P...>, PerLoop> {
  using type = std::variant<typename P::template cascade<PerLoop>...>;
};
/// The position of `kind` in the list, or the list's size.
template <class... P> constexpr std::size_t index_of(PairList<P...>, ControllerKind kind) noexcept {
  const ControllerKind kinds[] = {P::kind...};
  for (std::size_t i = 0; i < sizeof...(P); ++i)
    if (kinds[i] == kind) return i;
  return sizeof...(P);
}
/// f(alternative) for the variant's alternative (std::visit may throw, and firmware has no exceptions).
template <std::size_t I = 0, class V, class F> decltype(auto) visit_cascade(V& v, F&& f) noexcept {
  if constexpr (I + 1 == std::variant_size_v<std::remove_const_t<V>>) {
    return f(*std::get_if<I>(&v));
  } else {
    if (v.index() == I) return f(*std::get_if<I>(&v));
    return visit_cascade<I + 1>(v, static_cast<F&&>(f));
  }
}
}  // namespace detail

namespace detail {
template <class C, class... P> constexpr ControllerKind kind_in(PairList<P...>) noexcept {
  ControllerKind k{};
  ((std::is_same_v<typename P::template cascade<C::per_loop>, C> ? (k = P::kind, 0) : 0), ...);
  return k;
}
}  // namespace detail

/// The kind of a cascade of the list (e.g. of the firmware's FixedPair).
template <class C> constexpr ControllerKind kind_of() noexcept {
  return detail::kind_in<C>(ControllerPairs<typename C::Scalar>{});
}

/// The controller chosen at run time by kind, among every pair of the list (the simulator's and Python's):
/// a std::variant over the cascades, each with loops at their own rates. Firmware-friendly: parameters
/// and the rotor allocation set once, then update() at a fixed rate.
template <typename Scalar> class Controller {
  using Pairs = ControllerPairs<Scalar>;
  using Variant = typename detail::CascadeVariant<Pairs, true>::type;

 public:
  Controller() noexcept : Controller(ControllerKind{}, ControllerParams<Scalar>{}) {}
  Controller(ControllerKind kind, const ControllerParams<Scalar>& prm) noexcept : params_(prm) {
    emplace(0, std::make_index_sequence<Pairs::size>{});
    set_kind(kind);
  }

  void set_params(const ControllerParams<Scalar>& prm) noexcept {
    params_ = prm;
    visit([&](auto& c) { c.set_params(params_); });
  }
  /// Another pair: its cascade starts from rest (fresh state and output). A kind that is not in the list
  /// is kept, and update() rejects every step (StepResult::invalid_input).
  void set_kind(ControllerKind kind) noexcept {
    kind_ = kind;
    const std::size_t i = detail::index_of(Pairs{}, kind);
    known_ = i < Pairs::size;
    if (known_ && i != cascade_.index()) emplace(i, std::make_index_sequence<Pairs::size>{});
  }
  /// Zero every filter, integral and difference memory (e.g. on arming).
  void reset() noexcept {
    visit([](auto& c) { c.reset(); });
  }
  StepResult update(const ReferenceSample<Scalar>& ref, const PlantState<Scalar>& meas, Scalar dt_s) noexcept {
    if (!known_) return StepResult::invalid_input;
    return visit([&](auto& c) { return c.update(ref, meas, dt_s); });
  }

  const CascadeOutput<Scalar>& output() const noexcept {
    return visit([](const auto& c) -> const CascadeOutput<Scalar>& { return c.output(); });
  }
  const ControllerParams<Scalar>& params() const noexcept { return params_; }
  const RotorAllocation<Scalar>& allocation() const noexcept {
    return visit([](const auto& c) -> const RotorAllocation<Scalar>& { return c.allocation(); });
  }
  ControllerKind kind() const noexcept { return kind_; }
  /// The cascade of the pair, e.g. std::get_if<Cascade<...>>(&controller.cascade()) for its state.
  const Variant& cascade() const noexcept { return cascade_; }

 private:
  template <class F> decltype(auto) visit(F&& f) noexcept {
    return detail::visit_cascade(cascade_, static_cast<F&&>(f));
  }
  template <class F> decltype(auto) visit(F&& f) const noexcept {
    return detail::visit_cascade(cascade_, static_cast<F&&>(f));
  }
  template <std::size_t... I> void emplace(std::size_t i, std::index_sequence<I...>) noexcept {
    ((i == I ? (cascade_.template emplace<I>(params_), 0) : 0), ...);
  }

  ControllerParams<Scalar> params_;
  Variant cascade_;
  ControllerKind kind_;
  bool known_ = false;
};

/// One of [P]'s pairs with every loop at the control rate, fixed at compile time (Position:
/// conventional_backstepping or bio_backstepping; Rate: any RateLaw): only that pair's laws, parameters
/// and states. The type for a flight firmware (docs/firmware.md); its outputs are those of Controller with
/// the same kind and parameters, bit for bit (test_cascade).
template <typename Scalar, PositionLaw Position, RateLaw Rate>
using FixedPair = Cascade<Backstepping<Scalar, Position>, SlidingMode<Scalar, Rate>, false>;

}  // namespace bioquad
