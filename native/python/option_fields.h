#pragma once
// Options structs as Python sees them: flat keyword names mapped onto (possibly nested) fields
// of a C++ options struct. Defaults shown to Python are read from a default-constructed struct,
// so they are never typed twice (libigl-python-bindings convention).

#include <pybind11/pybind11.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "meshseg/errors.h"

namespace meshseg::python {

template <typename Options>
struct OptionField {
  const char* name;
  const char* help;
  std::function<pybind11::object(const Options&)> get;
  std::function<void(Options&, const pybind11::handle&)> set;
};

/// A field of a nested group: Options::*group then Group::*member.
template <typename Options, typename Group, typename Value>
OptionField<Options> nested_field(const char* name, const char* help, Group Options::*group,
                                  Value Group::*member) {
  return {
      name, help, [=](const Options& o) { return pybind11::cast(o.*group.*member); },
      [=](Options& o, const pybind11::handle& value) { o.*group.*member = value.cast<Value>(); }};
}

/// A direct field of Options.
template <typename Options, typename Value>
OptionField<Options> direct_field(const char* name, const char* help, Value Options::*member) {
  return {name, help, [=](const Options& o) { return pybind11::cast(o.*member); },
          [=](Options& o, const pybind11::handle& value) { o.*member = value.cast<Value>(); }};
}

template <typename Options>
pybind11::dict option_defaults(const std::vector<OptionField<Options>>& fields) {
  const Options defaults;
  pybind11::dict out;
  for (const auto& f : fields) out[f.name] = f.get(defaults);
  return out;
}

template <typename Options>
pybind11::dict option_help(const std::vector<OptionField<Options>>& fields) {
  pybind11::dict out;
  for (const auto& f : fields) out[f.name] = f.help;
  return out;
}

/// Options from a dict of keyword values; an unknown name or a value of the wrong type is an
/// InvalidInput (ValueError in Python) naming it. `what` names the option family in messages.
template <typename Options>
Options options_from_dict(const std::vector<OptionField<Options>>& fields,
                          const pybind11::dict& given, const std::string& what) {
  Options options;
  for (const auto& [key, value] : given) {
    const std::string name = pybind11::str(key);
    auto it = std::find_if(fields.begin(), fields.end(),
                           [&](const OptionField<Options>& f) { return name == f.name; });
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += std::string(known.empty() ? "" : ", ") + f.name;
      throw InvalidInput("unknown " + what + " option '" + name + "' (known: " + known + ")");
    }
    try {
      it->set(options, value);
    } catch (const pybind11::cast_error&) {
      throw InvalidInput(what + " option '" + name + "' has the wrong type (" +
                         std::string(pybind11::str(pybind11::type::of(value))) + ")");
    }
  }
  return options;
}

}  // namespace meshseg::python
