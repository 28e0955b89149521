// poise._core: a configuration struct's attributes from its field list
// (fields.hpp): def_readwrite per field, the docstring "<doc> [<unit>]; range <range>".
#pragma once

#include <pybind11/pybind11.h>

#include <deque>
#include <string>

#include "poise/common/config_error.hpp"
#include "poise/common/fields.hpp"

namespace poise::bindings {

/// The docstring of a field (kept alive for pybind11, which keeps the pointer).
inline const char* fieldDoc(const char* doc, const char* unit, const field::Range& range) {
  static std::deque<std::string> docs;
  std::string d = doc;
  if (unit && *unit) d += std::string(" [") + unit + "]";
  if (range.checked) d += "; range " + rangeText(range);
  docs.push_back(std::move(d));
  return docs.back().c_str();
}

template <class Class>
struct FieldBinder {
  Class& cls;
  template <class M, class T>
  void operator()(const char* name, M T::*member, const field::Range& range, const char* unit, const char* doc) {
    cls.def_readwrite(name, member, fieldDoc(doc, unit, range));
  }
};

/// def_readwrite for every field of T's list.
template <class T, class... Options>
pybind11::class_<T, Options...>& defFields(pybind11::class_<T, Options...>& cls) {
  FieldBinder<pybind11::class_<T, Options...>> b{cls};
  T::fields(b);
  return cls;
}

}  // namespace poise::bindings
