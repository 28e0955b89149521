// poise._core: the poise_rt configuration (poise/config/rt_config.hpp) — loaded
// and validated by the same C++ code the executable runs, so the virtual
// robot and any Python tool read the file exactly as poise_rt does.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tuple>

#include "poise/control/walking/walking_reference.hpp"
#include "poise/planning/lipm_mpc.hpp"
#include "poise/config/rt_config.hpp"
#include "poise/rt/rt_loop.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_rt(py::module_& m) {
  using rt::RtConfig;
  py::class_<RtConfig>(m, "RtConfig",
                       "A validated poise_rt configuration (load_rt_config). Read-only summary of its sections.")
      .def_property_readonly("source_path", [](const RtConfig& c) { return c.source_path; })
      .def_property_readonly("urdf_path", [](const RtConfig& c) { return c.robot.urdf_path; })
      .def_property_readonly("mjcf_path", [](const RtConfig& c) { return c.robot.mjcf_path; })
      .def_property_readonly("actuator_names", [](const RtConfig& c) { return c.robot.actuator_names; })
      .def_property_readonly("bus_kind", [](const RtConfig& c) { return std::string(rt::to_string(c.bus.kind)); },
                             "'can_mit' or 'ethercat'")
      .def_property_readonly("clock",
                             [](const RtConfig& c) {
                               return std::string(c.loop.clock == rt::LoopClock::kRealtime ? "realtime" : "bus");
                             })
      .def_property_readonly("period", [](const RtConfig& c) { return c.loop.period; }, "[s]")
      .def_property_readonly("watchdog_timeout", [](const RtConfig& c) { return c.safety.watchdog_timeout; }, "[s]")
      .def_property_readonly("controller", [](const RtConfig& c) { return c.controller; },
                             "the BalanceControllerConfig (a copy)")
      .def_property_readonly("log_columns", [](const RtConfig& c) { return rt::RtLoop::logColumns(c); },
                             "columns of poise_rt's log (after 'seq')")
      .def_property_readonly(
          "log_column_info",
          [](const RtConfig& c) {
            std::vector<std::tuple<std::string, std::string, std::string, std::string>> out;
            for (const auto& col : rt::RtLoop::logColumnInfo(c)) out.emplace_back(col.name, col.unit, col.group, col.doc);
            return out;
          },
          "(name, unit, group, doc) of each column of poise_rt's log (after 'seq'); unit '' for a code or a count")
      .def_property_readonly("ankle_geometry", [](const RtConfig& c) { return c.robot.ankle_geometry; },
                             "robot.ankle_geometry: [left, right] AnkleGeometry (a copy; unused by serial ankles)")
      .def_property_readonly("walking_enabled", [](const RtConfig& c) { return c.walking.enabled; })
      .def_property_readonly("walking_reference", [](const RtConfig& c) { return c.walking.reference; },
                             "walking.reference: the WalkingReferenceConfig (a copy)")
      .def_property_readonly("walking_mpc", [](const RtConfig& c) { return c.walking.mpc; },
                             "walking.mpc: the LipmMpcConfig (a copy)")
      .def_property_readonly("walking_scheduler", [](const RtConfig& c) { return c.walking.scheduler; },
                             "walking.scheduler: the MpcSchedulerConfig (a copy)")
      .def_property_readonly("command_port", [](const RtConfig& c) { return c.commands.port; },
                             "commands.port (0: no UDP channel)")
      .def_property_readonly("command_schedule",
                             [](const RtConfig& c) {
                               py::list out;
                               for (const auto& e : c.commands.schedule)
                                 out.append(py::make_tuple(e.t, e.walk, e.vx, e.vy, e.wz));
                               return out;
                             },
                             "commands.schedule as (t, walk, vx, vy, wz) tuples");
  m.def("rt_config_to_yaml", &rt::writeRtConfig, py::arg("config"),
        "Every key of a loaded RtConfig as YAML (what load_rt_config reads back to the same configuration); "
        "robot.urdf / robot.mjcf relative to the file it was loaded from.");
  m.def("load_rt_config", &rt::loadRtConfig, py::arg("path"),
        "Loads and validates a poise_rt YAML file; ValueError names the file, the field, the value and what was "
        "expected.");
  m.def("parse_rt_config", &rt::parseRtConfig, py::arg("yaml_text"), py::arg("origin"),
        "Same as load_rt_config from text; `origin` names it and resolves relative paths.");

  // the controller configuration alone: the one YAML reader / writer (poise.config, robot files)
  m.def(
      "controller_config_from_yaml",
      [](const std::string& yaml_text, const std::string& origin, const BalanceControllerConfig& base,
         const std::string& path, bool validate) {
        BalanceControllerConfig c = base;
        rt::readControllerConfig(yaml_text, origin, path, c, validate);
        return c;
      },
      py::arg("yaml_text"), py::arg("origin"), py::arg("base"), py::arg("path") = "", py::arg("validate") = true,
      "`base` with the YAML mapping's fields read over it (any subset), then validated. ValueError: "
      "'<origin>: <path.field> = <value>: expected <what>'. `path`: the mapping's dotted prefix in messages.");
  m.def("controller_config_to_yaml", &rt::writeControllerConfig, py::arg("config"),
        "The configurable fields of a BalanceControllerConfig as YAML (what controller_config_from_yaml reads).");
  auto table = [](const std::vector<rt::ConfigField>& fields) {
    py::list rows;
    for (const auto& f : fields) {
      py::dict row;
      row["path"] = f.path;
      row["type"] = f.type;
      row["range"] = f.range;
      row["unit"] = f.unit;
      row["default"] = f.default_value;
      row["doc"] = f.doc;
      rows.append(row);
    }
    return rows;
  };
  const char* fields_doc =
      "Every field of a configuration from its C++ field lists: [{path, type, range, unit, default (YAML), doc}], "
      "depth first, the defaults from `defaults`.";
  m.def(
      "config_fields", [table](const BalanceControllerConfig& d) { return table(rt::configFields(d)); },
      py::arg("defaults"), fields_doc);
  m.def(
      "config_fields", [table](const WalkingReferenceConfig& d) { return table(rt::configFields(d)); },
      py::arg("defaults"), fields_doc);
  m.def(
      "config_fields", [table](const LipmMpcConfig& d) { return table(rt::configFields(d)); }, py::arg("defaults"),
      fields_doc);
  m.def(
      "rt_section_fields", [table]() { return table(rt::rtSectionFields()); },
      "The fields of a poise_rt file's safety: and loop: sections (config_fields' rows, the C++ defaults).");

  // the loop's state and fault names (the log's `state` number and `faults` bits)
  py::list states, faults;
  for (int i = 0; i < rt::kNumRtStates; ++i) states.append(rt::to_string(static_cast<rt::RtState>(i)));
  for (int i = 0; i < rt::rt_fault::kCount; ++i) faults.append(rt::rt_fault::name(i));
  m.attr("RT_STATES") = py::tuple(states);
  m.attr("RT_FAULTS") = py::tuple(faults);
}

}  // namespace poise::bindings
