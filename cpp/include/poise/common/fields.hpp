// One field list per configuration struct. A struct declares its fields once,
//
//   template <class V> static void fields(V& v) {
//     v("toe", &WbcSole::toe, field::positive(), "m", "front edge ahead of the sole frame");
//     ...
//   }
//
// (name, member pointer, valid range, unit, one-line doc), and that list drives
// the YAML reader and writer (rt_config.cpp), the range checks of validate()
// (config_error.hpp: checkRanges), the Python bindings (def_readwrite with the
// unit and range in the docstring) and the generated configuration reference.
// Header-light: no YAML or Python here. Nested configuration structs, lists
// of them, enums (with fieldEnumNames), numbers, bools, strings, Eigen
// vectors/matrices and lists of names are all fields.
#pragma once

#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>

namespace poise {
namespace field {

/// The values a numeric field accepts: finite and within [lo, hi] (either end
/// open). `expected` is the text a violation gives after "expected " (nullptr:
/// written from the bounds, "in [lo, hi]", "> lo", ...). A range that is not
/// `checked` accepts every value of the field's type (strings, structs,
/// fields checked by a rule of their own in validate()).
struct Range {
  double lo{-std::numeric_limits<double>::infinity()};
  double hi{std::numeric_limits<double>::infinity()};
  bool lo_open{false};
  bool hi_open{false};
  bool checked{false};
  const char* expected{nullptr};

  constexpr bool contains(double v) const noexcept {
    if (!checked) return true;
    if (!(v - v == 0.0)) return false;  // NaN or ±inf
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
};

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Any value of the field's type (no range check).
constexpr Range any() { return Range{}; }
/// Any finite value.
constexpr Range finite(const char* expected = "a finite value") { return Range{-kInf, kInf, false, false, true, expected}; }
/// [lo, hi]
constexpr Range in(double lo, double hi, const char* expected = nullptr) { return Range{lo, hi, false, false, true, expected}; }
/// (lo, hi]
constexpr Range inOpenLow(double lo, double hi, const char* expected = nullptr) {
  return Range{lo, hi, true, false, true, expected};
}
/// (lo, hi)
constexpr Range inOpen(double lo, double hi, const char* expected = nullptr) { return Range{lo, hi, true, true, true, expected}; }
/// [lo, ∞)
constexpr Range atLeast(double lo, const char* expected = nullptr) { return Range{lo, kInf, false, false, true, expected}; }
/// (lo, ∞)
constexpr Range above(double lo, const char* expected = nullptr) { return Range{lo, kInf, true, false, true, expected}; }
/// (0, ∞)
constexpr Range positive(const char* expected = "a finite value > 0") { return above(0.0, expected); }
/// [0, ∞)
constexpr Range nonNegative(const char* expected = "a finite value >= 0") { return atLeast(0.0, expected); }

/// An enum's value and its name in YAML / Python.
template <class E>
struct EnumName {
  E value;
  const char* name;
};
/// The names of an enum: `fieldEnumNames(E{})`, found by ADL, returns one of these.
template <class E>
struct EnumNames {
  const EnumName<E>* first;
  std::size_t size;
  const EnumName<E>* begin() const { return first; }
  const EnumName<E>* end() const { return first + size; }
};

/// A visitor that does nothing (to ask whether a type has a field list).
struct Probe {
  template <class M, class T>
  void operator()(const char*, M T::*, const Range&, const char*, const char*) {}
};

/// True if T declares `template <class V> static void fields(V&)`.
template <class T, class = void>
struct HasFields : std::false_type {};
template <class T>
struct HasFields<T, std::void_t<decltype(T::fields(std::declval<Probe&>()))>> : std::true_type {};
template <class T>
constexpr bool kHasFields = HasFields<T>::value;

/// True if an enum E has names (fieldEnumNames(E) found by ADL).
template <class E, class = void>
struct HasEnumNames : std::false_type {};
template <class E>
struct HasEnumNames<E, std::void_t<decltype(fieldEnumNames(std::declval<E>()))>> : std::true_type {};

}  // namespace field
}  // namespace poise
