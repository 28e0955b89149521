// The field lists (fields.hpp) drive the one YAML reader and writer of the
// controller configuration: every struct round-trips through YAML (write →
// read → equal, every field given a value of its own), every declared range is
// the one validate() enforces (a value outside it is refused naming the dotted
// field), and an unknown key names the closest one.
#define BOOST_TEST_MODULE config_fields
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "poise/config/rt_config.hpp"

using namespace poise;
using namespace poise::rt;

namespace {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

/// Gives every field a value of its own (not its default): k counts the fields.
struct Perturb {
  int k = 0;
  template <class S>
  void all(S& s) {
    auto v = [&](const char*, auto S::*member, const field::Range&, const char*, const char*) { set(s.*member); };
    S::fields(v);
  }
  void set(double& x) { x = 0.1 + 1.0 / (3.0 + ++k); }
  void set(int& x) { x = 100 + ++k; }
  void set(bool& x) { x = !x; ++k; }
  void set(std::string& x) { x = "name_" + std::to_string(++k); }
  void set(AnkleKind& x) { x = x == AnkleKind::kParallel ? AnkleKind::kSerial : AnkleKind::kParallel; }
  void set(WbcSolver& x) { x = x == WbcSolver::kQp ? WbcSolver::kJerk : WbcSolver::kQp; }
  void set(Vec2& x) {
    for (int i = 0; i < 2; ++i) set(x[i]);
  }
  void set(Vec3& x) {
    for (int i = 0; i < 3; ++i) set(x[i]);
  }
  void set(Mat3& x) {
    for (int i = 0; i < 9; ++i) set(x.data()[i]);
  }
  void set(std::vector<std::string>& x) { x = {"a_" + std::to_string(++k), "b_" + std::to_string(++k)}; }
  void set(VecX& x) {
    x.resize(2);
    for (Eigen::Index i = 0; i < 2; ++i) set(x[i]);
  }
  template <class T, std::size_t N>
  void set(std::array<T, N>& x) {
    for (auto& e : x) all(e);
  }
  template <class T, std::enable_if_t<field::kHasFields<T>, int> = 0>
  void set(T& x) {
    all(x);
  }
  template <class T, std::enable_if_t<field::kHasFields<T>, int> = 0>
  void set(std::vector<T>& x) {
    x.resize(2);
    for (auto& e : x) all(e);
  }
};

/// Field-by-field equality over the lists; the first difference named in `diff`.
struct Equal {
  std::string diff;
  template <class S>
  bool all(const S& a, const S& b, const std::string& path) {
    auto v = [&](const char* name, auto S::*member, const field::Range&, const char*, const char*) {
      if (diff.empty() && !same(a.*member, b.*member, path + "." + name)) diff = path + "." + name;
    };
    S::fields(v);
    return diff.empty();
  }
  template <class T>
  bool same(const T& a, const T& b, const std::string& path) {
    if constexpr (field::kHasFields<T>) {
      return all(a, b, path);
    } else if constexpr (IsVector<T>::value || IsArray<T>::value) {
      if (a.size() != b.size()) return false;
      for (std::size_t i = 0; i < a.size(); ++i)
        if (!same(a[i], b[i], path + "[" + std::to_string(i) + "]")) return false;
      return true;
    } else {
      return a == b;  // exact: the writer writes every double so that it reads back bit for bit
    }
  }
};

BalanceControllerConfig valid() {
  BalanceControllerConfig c;
  c.actuator_names = {"left_hip"};
  return c;
}

std::string errorOf(const std::string& yaml, BalanceControllerConfig c = valid()) {
  try {
    readControllerConfig(yaml, "cfg.yaml", "", c, true);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// `value` at the dotted `path` as a YAML flow mapping ("[]": the list's first entry).
std::string yamlAt(const std::string& path, const std::string& value) {
  const std::size_t dot = path.find('.');
  const std::string head = path.substr(0, dot);
  const std::string inner = dot == std::string::npos ? value : yamlAt(path.substr(dot + 1), value);
  if (head.size() > 2 && head.compare(head.size() - 2, 2, "[]") == 0)
    return "{" + head.substr(0, head.size() - 2) + ": [" + inner + ", {}]}";
  return "{" + head + ": " + inner + "}";
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_struct_round_trips_through_yaml) {
  BalanceControllerConfig c = valid();
  Perturb perturb;
  perturb.all(c);
  BOOST_TEST(perturb.k > 100);  // every field of every struct got a value of its own
  const std::string text = writeControllerConfig(c);
  BalanceControllerConfig back = valid();
  readControllerConfig(text, "written.yaml", "", back, false);
  Equal eq;
  BOOST_TEST(eq.all(c, back, "controller"), "differs at " << eq.diff << "\n" << text);
  BOOST_TEST(writeControllerConfig(back) == text);

  // the defaults too, and the robot's fields are not written
  const BalanceControllerConfig d = valid();
  BalanceControllerConfig d2 = valid();
  readControllerConfig(writeControllerConfig(d), "d.yaml", "", d2, true);
  Equal eq2;
  BOOST_TEST(eq2.all(d, d2, "controller"), eq2.diff);
  BOOST_TEST(writeControllerConfig(d).find("actuator_names") == std::string::npos);
  BOOST_TEST(writeControllerConfig(d).find("ankle_geometry") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_value_outside_a_declared_range_is_refused_naming_the_field) {
  int checked = 0;
  for (const ConfigField& f : configFields(valid())) {
    if (f.range == "any" || f.range == "finite") continue;
    // a value below the lower bound: "[lo, hi]", "(lo, hi]", "> lo", ">= lo"
    std::string r = f.range;
    const std::size_t at = r.find_first_of("0123456789-");
    const double lo = std::stod(r.substr(at));
    std::ostringstream bad;
    bad << (f.type == "int" ? std::to_string(static_cast<long long>(lo) - 1) : std::to_string(lo - 1.0));
    const std::string yaml = yamlAt(f.path, bad.str());
    std::string path = f.path;
    for (std::size_t p; (p = path.find("[]")) != std::string::npos;) path.replace(p, 2, "[0]");
    const std::string msg = errorOf(yaml);
    BOOST_TEST_INFO(yaml << " → " << msg);
    BOOST_TEST(msg.rfind("cfg.yaml: " + path + " = ", 0) == 0u);
    BOOST_TEST(msg.find(": expected ") != std::string::npos);
    ++checked;
  }
  BOOST_TEST(checked > 60);
  BOOST_TEST(errorOf("") == "");  // the defaults are valid
  BOOST_TEST(errorOf("wbc: {friction: -0.5}") == "cfg.yaml: wbc.friction = -0.5: expected a finite value > 0");
  BOOST_TEST(errorOf("push_recovery: {engage_time: 0}") == "cfg.yaml: push_recovery.engage_time = 0: expected in (0, 1]");
  BOOST_TEST(errorOf("ekf: {contact: {dwell_ticks: 0}}") == "cfg.yaml: ekf.contact.dwell_ticks = 0: expected in [1, 10000]");
}

BOOST_AUTO_TEST_CASE(unknown_keys_and_wrong_types_name_the_dotted_field) {
  const std::string unknown = errorOf("wbc:\n  frictoin: 0.5\n");
  BOOST_TEST_INFO(unknown);
  BOOST_TEST(unknown.rfind("cfg.yaml: wbc.frictoin: unknown key, expected a known key (w_com, ", 0) == 0u);
  BOOST_TEST(unknown.find("did you mean 'friction'?") != std::string::npos);
  BOOST_TEST(errorOf("ekf: {contact: {force_onn: 1}}").find("ekf.contact.force_onn: unknown key") != std::string::npos);
  BOOST_TEST(errorOf("wbc: {max_iterations: 2.5}") ==
             "cfg.yaml: wbc.max_iterations = 2.5: expected an integer in [-2147483648, 2147483647]");
  BOOST_TEST(errorOf("wbc: {ankles: [{kind: spherical}, {}]}") ==
             "cfg.yaml: wbc.ankles[0].kind = spherical: expected one of parallel serial");
  BOOST_TEST(errorOf("wbc: {torso_frame: 3}") == "cfg.yaml: wbc.torso_frame = 3: expected a string");
  BOOST_TEST(errorOf("actuator_names: [a]").find("actuator_names = [a]: expected no value here") != std::string::npos);
  // a list entry is read over the current entry at its index
  BalanceControllerConfig c = valid();
  c.wbc.ankles[0].roll_joint = "left_ankle_roll";
  c.wbc.ankles[1].roll_joint = "right_ankle_roll";
  readControllerConfig("wbc: {ankles: [{motor_torque_max: 50}, {kind: serial}]}", "x.yaml", "", c, true);
  BOOST_TEST(c.wbc.ankles[0].roll_joint == "left_ankle_roll");
  BOOST_TEST(c.wbc.ankles[0].motor_torque_max == 50.0);
  BOOST_TEST(c.wbc.ankles[1].roll_joint == "right_ankle_roll");
  BOOST_TEST((c.wbc.ankles[1].kind == AnkleKind::kSerial));
}

BOOST_AUTO_TEST_CASE(the_field_table_lists_every_field_with_its_default) {
  const auto rows = configFields(valid());
  auto row = [&](const std::string& path) {
    for (const auto& r : rows)
      if (r.path == path) return r;
    BOOST_FAIL("no row " << path);
    return ConfigField{};
  };
  BOOST_TEST(row("wbc.friction").type == "float");
  BOOST_TEST(row("wbc.friction").range == "> 0");
  BOOST_TEST(row("wbc.friction").default_value == "0.7");
  BOOST_TEST(row("wbc.sole.toe").unit == "m");
  BOOST_TEST(row("wbc.ankles[].kind").type == "parallel | serial");
  BOOST_TEST(row("ekf.contact.dwell_ticks").range == "[1, 10000]");
  BOOST_TEST(row("dt").range == "(0, 0.01]");
  BOOST_TEST(row("momentum.joints").type == "list of str");
  BOOST_TEST(row("ekf.R_base_imu").default_value == "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]");
  for (const auto& r : rows) BOOST_TEST(!r.doc.empty(), r.path);

  // the poise_rt sections of their own
  const auto rt_rows = rtSectionFields();
  bool clock = false, watchdog = false;
  for (const auto& r : rt_rows) {
    BOOST_TEST(!r.doc.empty(), r.path);
    if (r.path == "loop.clock") clock = r.type == "realtime | bus" && r.default_value == "realtime";
    if (r.path == "safety.watchdog_timeout") watchdog = r.range == "(0, 1]" && r.unit == "s";
  }
  BOOST_TEST(clock);
  BOOST_TEST(watchdog);
}
