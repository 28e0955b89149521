// RtConfig loader: YAML (yaml-cpp) → the C++ configuration structs, and the
// writer back to YAML. A struct with a field list (`fields()`, fields.hpp) is
// read, written and tabulated generically over it; the others have a
// `Mapping` table here. Every read knows its dotted path so that an error
// names the file, the field, the value and what was expected.
#include "poise/config/rt_config.hpp"

#include "poise/common/config_error.hpp"
#include "poise/control/walking/walking_reference.hpp"
#include "poise/drivers/udp/udp_socket.hpp"
#include "poise/planning/lipm_mpc.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace poise {
namespace rt {

const char* to_string(BusKind k) noexcept { return k == BusKind::kEthercat ? "ethercat" : "can_mit"; }

RobotModelOptions RobotSection::modelOptions() const {
  RobotModelOptions o;
  o.armature.assign(armature.begin(), armature.end());
  o.contact_frames = contact_frames;
  return o;
}

int BusSection::numActuators() const {
  return kind == BusKind::kEthercat ? static_cast<int>(ethercat.drives.size()) : static_cast<int>(can.motors.size());
}

namespace {

struct Ctx {
  std::string origin;        // file name for messages
  std::filesystem::path dir; // for relative paths
};

std::string show(const YAML::Node& n) {
  if (!n || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  std::string s = e.c_str();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

[[noreturn]] void fail(const Ctx& ctx, const std::string& path, const std::string& value, const std::string& expected) {
  throw std::invalid_argument(ctx.origin + ": " + path + " = " + value + ": expected " + expected);
}
[[noreturn]] void fail(const Ctx& ctx, const std::string& path, const YAML::Node& n, const std::string& expected) {
  fail(ctx, path, show(n), expected);
}

std::string child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string item(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---- scalars and small containers ------------------------------------------------

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, double& out) {
  if (!n.IsScalar()) fail(ctx, path, n, "a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(ctx, path, n, "a number");
  }
  if (!std::isfinite(v)) fail(ctx, path, n, "a finite number");
  out = v;
}

long long readInteger(const Ctx& ctx, const YAML::Node& n, const std::string& path, long long lo, long long hi) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!n.IsScalar()) fail(ctx, path, n, range);
  long long v = 0;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    fail(ctx, path, n, range);
  }
  if (v < lo || v > hi) fail(ctx, path, n, range);
  return v;
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, int& out) {
  out = static_cast<int>(readInteger(ctx, n, path, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint8_t& out) {
  out = static_cast<std::uint8_t>(readInteger(ctx, n, path, 0, 255));
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint16_t& out) {
  out = static_cast<std::uint16_t>(readInteger(ctx, n, path, 0, 65535));
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint32_t& out) {
  out = static_cast<std::uint32_t>(readInteger(ctx, n, path, 0, 4294967295LL));
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bool& out) {
  if (!n.IsScalar()) fail(ctx, path, n, "a bool (true / false)");
  try {
    out = n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(ctx, path, n, "a bool (true / false)");
  }
}

/// A plain (unquoted) scalar that YAML would read as a number, a bool or null.
bool looksTyped(const YAML::Node& n) {
  if (n.Tag() != "?") return false;  // quoted, or tagged !!str
  const std::string& s = n.Scalar();
  // YAML 1.1's bools and nulls (PyYAML's reading): a string spelled so must be quoted
  static const char* const kWords[] = {"true", "false", "True", "False", "TRUE", "FALSE", "yes", "no", "Yes", "No",
                                       "YES", "NO", "on", "off", "On", "Off", "ON", "OFF", "y", "n", "Y", "N",
                                       "null", "Null", "NULL", "~"};
  for (const char* w : kWords)
    if (s == w) return true;
  double d = 0.0;
  return YAML::convert<double>::decode(n, d);
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::string& out) {
  if (!n.IsScalar() || looksTyped(n)) fail(ctx, path, n, "a string");
  out = n.Scalar();
}

template <class Matrix>
void readMatrix(const Ctx& ctx, const YAML::Node& n, const std::string& path, Matrix& out) {
  constexpr int R = Matrix::RowsAtCompileTime, C = Matrix::ColsAtCompileTime;
  const std::string shape = C == 1 ? "a list of " + std::to_string(R) + " numbers"
                                   : "a " + std::to_string(R) + "×" + std::to_string(C) + " list of lists of numbers";
  if (!n.IsSequence() || n.size() != static_cast<std::size_t>(R)) fail(ctx, path, n, shape);
  for (int i = 0; i < R; ++i) {
    const YAML::Node row = n[static_cast<std::size_t>(i)];
    if (C == 1) {
      read(ctx, row, item(path, static_cast<std::size_t>(i)), out(i, 0));
      continue;
    }
    if (!row.IsSequence() || row.size() != static_cast<std::size_t>(C)) fail(ctx, path, n, shape);
    for (int j = 0; j < C; ++j)
      read(ctx, row[static_cast<std::size_t>(j)], item(item(path, static_cast<std::size_t>(i)), static_cast<std::size_t>(j)),
           out(i, j));
  }
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, Vec3& out) { readMatrix(ctx, n, path, out); }
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, Mat3& out) { readMatrix(ctx, n, path, out); }
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, Vec2& out) { readMatrix(ctx, n, path, out); }
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, VecX& out) {
  if (n.IsNull()) {
    out.resize(0);
    return;
  }
  if (!n.IsSequence()) fail(ctx, path, n, "a list of numbers");
  VecX v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) read(ctx, n[i], item(path, i), v[static_cast<Eigen::Index>(i)]);
  out = std::move(v);
}

// The one struct with a reader of its own, declared before the templates that
// call it (the calls are resolved at the template's definition).
void read(const Ctx&, const YAML::Node&, const std::string&, BalanceControllerConfig&);

/// A struct with a field list: a mapping of its fields.
template <class T, std::enable_if_t<field::kHasFields<T>, int> = 0>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, T& out);
/// An enum with names (fieldEnumNames): one of them.
template <class E, std::enable_if_t<field::HasEnumNames<E>::value, int> = 0>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, E& out);
template <class T>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::vector<T>& out);
template <class T, std::size_t N>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::array<T, N>& out);

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::map<std::string, double>& out) {
  if (n.IsNull()) {
    out.clear();
    return;
  }
  if (!n.IsMap()) fail(ctx, path, n, "a mapping of name: number");
  out.clear();
  for (const auto& kv : n) {
    const std::string key = kv.first.Scalar();
    read(ctx, kv.second, child(path, key), out[key]);
  }
}

// ---- mappings -------------------------------------------------------------------------

/// Reads the listed keys of a YAML mapping; finish() rejects any other key,
/// naming the valid ones and the closest.
class Mapping {
 public:
  Mapping(const Ctx& ctx, const YAML::Node& n, std::string path) : ctx_(ctx), node_(n), path_(std::move(path)) {
    if (n && !n.IsNull() && !n.IsMap()) fail(ctx, path_.empty() ? "(top level)" : path_, n, "a mapping");
  }
  template <class T>
  Mapping& operator()(const char* key, T& target) {
    keys_.emplace_back(key);
    if (node_ && node_.IsMap()) {
      const YAML::Node value = node_[key];
      if (value) read(ctx_, value, child(path_, key), target);
    }
    return *this;
  }
  /// A key read by the caller (declared so that finish() accepts it).
  YAML::Node take(const char* key) {
    keys_.emplace_back(key);
    return node_ && node_.IsMap() ? node_[key] : YAML::Node();
  }
  bool has(const char* key) const { return node_ && node_.IsMap() && node_[key]; }
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) continue;
      std::string valid, closest;
      int best = 1 << 20;
      for (const auto& k : keys_) {
        valid += (valid.empty() ? "" : ", ") + k;
        const int d = editDistance(key, k);
        if (d < best) best = d, closest = k;
      }
      std::string expected = "a known key (" + valid + ")";
      if (best <= 3) expected += "; did you mean '" + closest + "'?";
      throw std::invalid_argument(ctx_.origin + ": " + child(path_, key) + ": unknown key, expected " + expected);
    }
  }

 private:
  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> keys_;
};

template <class T>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::vector<T>& out) {
  if (n.IsNull()) {
    out.clear();
    return;
  }
  if (!n.IsSequence()) fail(ctx, path, n, "a list");
  // entry i is read over the current entry i (a mapping overrides some of its
  // fields), entries beyond the current ones over the first
  std::vector<T> values;
  values.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    values.push_back(i < out.size() ? out[i] : (out.empty() ? T{} : out.front()));
    read(ctx, n[i], item(path, i), values.back());
  }
  out = std::move(values);
}

template <class T, std::size_t N>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::array<T, N>& out) {
  if (!n.IsSequence() || n.size() != N) fail(ctx, path, n, "a list of " + std::to_string(N));
  for (std::size_t i = 0; i < N; ++i) read(ctx, n[i], item(path, i), out[i]);
}

// generic over the field lists
template <class T>
struct FieldReader {
  Mapping& m;
  T& target;
  template <class M>
  void operator()(const char* key, M T::*member, const field::Range&, const char*, const char*) {
    m(key, target.*member);
  }
};
template <class T, std::enable_if_t<field::kHasFields<T>, int>>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, T& out) {
  Mapping m(ctx, n, path);
  FieldReader<T> r{m, out};
  T::fields(r);
  m.finish();
}
template <class E, std::enable_if_t<field::HasEnumNames<E>::value, int>>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, E& out) {
  const auto names = fieldEnumNames(E{});
  std::string expected = "one of";  // readChoice's format
  for (const auto& e : names) expected += std::string(" ") + e.name;
  if (!n.IsScalar()) fail(ctx, path, n, expected);
  for (const auto& e : names)
    if (n.Scalar() == e.name) {
      out = e.value;
      return;
    }
  fail(ctx, path, n, expected);
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, BalanceControllerConfig& c) {
  Mapping m(ctx, n, path);
  for (const char* robot_key : {"actuator_names", "ankle_geometry"})
    if (m.has(robot_key))
      fail(ctx, child(path, robot_key), n[robot_key], std::string("no value here: it comes from robot.") + robot_key);
  m.take("actuator_names");
  m.take("ankle_geometry");
  FieldReader<BalanceControllerConfig> r{m, c};
  BalanceControllerConfig::fields(r);
  m.finish();
}

// ---- the writer and the field table (over the field lists) ----------------------------

/// The shortest text that reads back to the same double, with a decimal point
/// (YAML 1.1 readers such as PyYAML take "1e-05" for a string, "1.0e-05" for a float).
std::string numberText(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string t(buf, res.ptr);
  if (t.find_first_of(".en") == std::string::npos) return t + ".0";
  const std::size_t e = t.find('e');
  if (e != std::string::npos && t.find('.') == std::string::npos) t.insert(e, ".0");
  return t;
}

/// Does YAML read this plain scalar as something other than a string?
bool stringNeedsQuotes(const std::string& s) {
  if (s.empty()) return true;
  try {
    const YAML::Node n = YAML::Load(s);
    return !n.IsScalar() || looksTyped(n) || n.Scalar() != s;
  } catch (const YAML::Exception&) {
    return true;
  }
}

template <class T>
constexpr bool kIsScalarLike = std::is_arithmetic_v<T> || std::is_same_v<T, std::string> || std::is_enum_v<T>;

void write(YAML::Emitter& e, double v) { e << numberText(v); }
void write(YAML::Emitter& e, bool v) { e << (v ? "true" : "false"); }
void write(YAML::Emitter& e, const std::string& v) {
  if (stringNeedsQuotes(v))
    e << YAML::DoubleQuoted << v;
  else
    e << v;
}
template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
void write(YAML::Emitter& e, T v) {
  e << std::to_string(static_cast<long long>(v));
}
template <class E, std::enable_if_t<field::HasEnumNames<E>::value, int> = 0>
void write(YAML::Emitter& e, E v) {
  for (const auto& n : fieldEnumNames(E{}))
    if (n.value == v) {
      e << n.name;
      return;
    }
  e << std::to_string(static_cast<long long>(v));
}
template <class Matrix, std::enable_if_t<std::is_base_of_v<Eigen::MatrixBase<Matrix>, Matrix>, int> = 0>
void write(YAML::Emitter& e, const Matrix& m) {
  if (Matrix::ColsAtCompileTime == 1) {
    e << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < m.rows(); ++i) write(e, m(i, 0));
    e << YAML::EndSeq;
    return;
  }
  e << YAML::BeginSeq;
  for (int i = 0; i < m.rows(); ++i) {
    e << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < m.cols(); ++j) write(e, m(i, j));
    e << YAML::EndSeq;
  }
  e << YAML::EndSeq;
}
template <class T, std::enable_if_t<field::kHasFields<T>, int> = 0>
void write(YAML::Emitter& e, const T& c);
template <class Seq>
void writeSequence(YAML::Emitter& e, const Seq& v) {
  using T = std::decay_t<decltype(*std::begin(v))>;
  if (kIsScalarLike<T> || std::size(v) == 0) e << YAML::Flow;
  e << YAML::BeginSeq;
  for (const auto& x : v) write(e, x);
  e << YAML::EndSeq;
}
template <class T>
void write(YAML::Emitter& e, const std::vector<T>& v) { writeSequence(e, v); }
void write(YAML::Emitter& e, const std::map<std::string, double>& m) {
  if (m.empty()) e << YAML::Flow;
  e << YAML::BeginMap;
  for (const auto& [k, x] : m) {
    e << YAML::Key << k << YAML::Value;
    write(e, x);
  }
  e << YAML::EndMap;
}
template <class T, std::size_t N>
void write(YAML::Emitter& e, const std::array<T, N>& v) { writeSequence(e, v); }

template <class T>
struct FieldWriter {
  YAML::Emitter& e;
  const T& c;
  template <class M>
  void operator()(const char* key, M T::*member, const field::Range&, const char*, const char*) {
    e << YAML::Key << key << YAML::Value;
    write(e, c.*member);
  }
};
template <class T, std::enable_if_t<field::kHasFields<T>, int>>
void write(YAML::Emitter& e, const T& c) {
  e << YAML::BeginMap;
  FieldWriter<T> w{e, c};
  T::fields(w);
  e << YAML::EndMap;
}

/// A value as one line of YAML (flow style), for the field table.
template <class M>
std::string flowText(const M& v) {
  YAML::Emitter e;
  e << YAML::Flow;
  write(e, v);
  return e.c_str();
}

template <class M>
std::string typeName() {
  if constexpr (std::is_same_v<M, bool>) return "bool";
  else if constexpr (std::is_integral_v<M>) return "int";
  else if constexpr (std::is_floating_point_v<M>) return "float";
  else if constexpr (std::is_same_v<M, std::string>) return "str";
  else if constexpr (std::is_same_v<M, Vec3>) return "list of 3 floats";
  else if constexpr (std::is_same_v<M, Mat3>) return "3×3 list of lists of floats";
  else if constexpr (std::is_same_v<M, Vec2>) return "list of 2 floats";
  else if constexpr (std::is_same_v<M, VecX>) return "list of floats";
  else if constexpr (std::is_same_v<M, std::map<std::string, double>>) return "mapping of name: float";
  else if constexpr (std::is_enum_v<M>) {
    std::string t;
    for (const auto& n : fieldEnumNames(M{})) t += (t.empty() ? "" : " | ") + std::string(n.name);
    return t;
  } else if constexpr (field::kHasFields<M>) return "mapping";
  else return "list";
}

template <class T>
struct IsList : std::false_type {};
template <class T>
struct IsList<std::vector<T>> : std::true_type {};
template <class T, std::size_t N>
struct IsList<std::array<T, N>> : std::true_type {};

template <class T>
void tabulate(const T& c, const std::string& path, std::vector<ConfigField>& rows);

template <class T>
struct FieldTabulator {
  const T& c;
  const std::string& path;
  std::vector<ConfigField>& rows;
  template <class M>
  void operator()(const char* key, M T::*member, const field::Range& r, const char* unit, const char* doc) {
    const std::string p = child(path, key);
    const M& v = c.*member;
    ConfigField row{p, "", rangeText(r), unit, "", doc};
    if constexpr (field::kHasFields<M>) {
      row.type = "mapping";
      rows.push_back(row);
      tabulate(v, p, rows);
    } else if constexpr (IsList<M>::value) {
      using E = typename M::value_type;
      if constexpr (field::kHasFields<E>) {
        const bool fixed = !std::is_same_v<M, std::vector<E>>;
        row.type = fixed ? "list of " + std::to_string(v.size()) + " mappings" : "list of mappings";
        rows.push_back(row);
        tabulate(v.empty() ? E{} : v[0], p + "[]", rows);
      } else {
        row.type = "list of " + typeName<E>();
        row.default_value = flowText(v);
        rows.push_back(row);
      }
    } else {
      row.type = typeName<M>();
      row.default_value = flowText(v);
      rows.push_back(row);
    }
  }
};
template <class T>
void tabulate(const T& c, const std::string& path, std::vector<ConfigField>& rows) {
  FieldTabulator<T> t{c, path, rows};
  T::fields(t);
}

// ---- sections ----------------------------------------------------------------------------

std::string resolvePath(const Ctx& ctx, const std::string& p) {
  if (p.empty()) return p;
  std::filesystem::path fp(p);
  if (fp.is_relative()) fp = ctx.dir / fp;
  return fp.lexically_normal().string();
}

void readRobot(const Ctx& ctx, const YAML::Node& n, RobotSection& r) {
  if (!n) fail(ctx, "robot", n, "a mapping (urdf, actuator_names, ankle_geometry, ...)");
  read(ctx, n, "robot", r);
  if (r.urdf_path.empty()) fail(ctx, "robot.urdf", n["urdf"], "the path of the control model's URDF");
  r.urdf_path = resolvePath(ctx, r.urdf_path);
  if (!std::filesystem::is_regular_file(r.urdf_path)) fail(ctx, "robot.urdf", r.urdf_path, "an existing file");
  r.mjcf_path = resolvePath(ctx, r.mjcf_path);
  if (r.actuator_names.empty()) fail(ctx, "robot.actuator_names", n["actuator_names"], "a non-empty list of names");
  if (r.contact_frames.size() != 2)
    fail(ctx, "robot.contact_frames", n["contact_frames"], "two frame names (left, right sole)");
}

// A parallel ankle's linkage must assemble (a serial ankle's geometry is unused).
void checkAnkleGeometry(const Ctx& ctx, const RobotSection& r, const WbcConfig& wbc) {
  for (std::size_t side = 0; side < 2; ++side) {
    if (wbc.ankles[side].kind != AnkleKind::kParallel) continue;
    try {
      ParallelAnkle check(r.ankle_geometry[side]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(ctx.origin + ": " + item("robot.ankle_geometry", side) + ": " + e.what());
    }
  }
}

void readBus(const Ctx& ctx, const YAML::Node& n, BusSection& b) {
  if (!n) fail(ctx, "bus", n, "a mapping with kind: can_mit | ethercat");
  if (n.IsMap() && !n["kind"]) fail(ctx, "bus.kind", n["kind"], "one of can_mit ethercat");
  read(ctx, n, "bus", b);
  try {
    if (b.kind == BusKind::kCanMit) {
      b.can.validate();
    } else {
      b.ethercat.validate();
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(ctx.origin + ": bus." + (b.kind == BusKind::kCanMit ? "can" : "ethercat") + ": " +
                                e.what());
  }
  if (b.kind == BusKind::kCanMit && b.transport == CanTransportKind::kUdp) {
    if (b.can_udp.local_port == 0)
      fail(ctx, "bus.can_udp.local_port", "0", "a fixed port in [1, 65535] (the robot sends there)");
    if (b.can_udp.remote_port == 0)
      fail(ctx, "bus.can_udp.remote_port", "0", "the robot's port in [1, 65535]");
  }
  if (b.kind == BusKind::kEthercat && b.ethercat.slave_port == 0)
    fail(ctx, "bus.ethercat.slave_port", "0", "the slaves' port in [1, 65535]");
}

/// checkRanges(owner, s), its message given the file.
template <class S>
void checkSection(const Ctx& ctx, const std::string& owner, const S& s) {
  try {
    checkRanges(owner, s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(ctx.origin + ": " + e.what());
  }
}

void readSafety(const Ctx& ctx, const YAML::Node& n, SafetySection& s) {
  read(ctx, n, "safety", s);
  checkSection(ctx, "safety", s);
  if (!(s.device_timeout >= s.watchdog_timeout && s.device_timeout <= 1.0))
    fail(ctx, "safety.device_timeout", configValueText(s.device_timeout), "a time in [watchdog_timeout, 1] s");
}

void readLoop(const Ctx& ctx, const YAML::Node& n, LoopSection& l) {
  read(ctx, n, "loop", l);
  checkSection(ctx, "loop", l);
  const bool pow2 = l.log_capacity >= 16 && l.log_capacity <= (1 << 22) && (l.log_capacity & (l.log_capacity - 1)) == 0;
  if (!pow2) fail(ctx, "loop.log_capacity", configValueText(l.log_capacity), "a power of two in [16, 4194304]");
  if (!(l.busy_wait < l.period)) fail(ctx, "loop.busy_wait", configValueText(l.busy_wait), "a time in [0, loop.period) s");
}

/// c.validate(), its message re-raised with the file and the YAML path of the
/// field ("WbcConfig.friction = …" → "<file>: controller.wbc.friction = …").
void validateController(const Ctx& ctx, const std::string& path, const BalanceControllerConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    const std::string top = path.empty() ? "" : path + ".";
    for (const auto& [cpp, yaml] : std::initializer_list<std::pair<const char*, const char*>>{
             {"BalanceControllerConfig.", ""},
             {"WbcConfig.", "wbc."},
             {"EkfConfig.", "ekf."},
             {"MomentumCoordinationConfig.", "momentum."},
             {"TorsoAttitudeConfig.", "torso_attitude."},
             {"PushRecoveryConfig.", "push_recovery."},
             {"FootTiltConfig.", "foot_tilt."},
             {"AdmittanceConfig.", "admittance."},
             {"EmbeddedMotionConfig.", "embedded_motion."},
             {"PostureWaveConfig.", "posture_wave."},
             {"VibrationDampingConfig.", "vibration_damping."},
             {"GmcConfig.", "gmc."},
             {"RecoveryStepConfig.", "recovery_step."}})
      if (msg.rfind(cpp, 0) == 0) {
        msg = top + yaml + msg.substr(std::string(cpp).size());
        break;
      }
    throw std::invalid_argument(ctx.origin + ": " + msg);
  }
}

// Rethrows a nested validate()'s message with the file and the YAML path of its section.
template <class F>
void validated(const Ctx& ctx, const char* section, F&& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(ctx.origin + ": " + section + ": " + e.what());
  }
}

void readWalking(const Ctx& ctx, const YAML::Node& n, WalkingSection& w) {
  read(ctx, n, "walking", w);
  checkSection(ctx, "walking", w);
  validated(ctx, "walking.scheduler", [&] { w.scheduler.validate(); });
  if (!(w.max_plan_age >= 2.0 * w.scheduler.period && w.max_plan_age <= 1.0))
    fail(ctx, "walking.max_plan_age", configValueText(w.max_plan_age), "a time in [2 × walking.scheduler.period, 1] s");
  if (!w.enabled) return;
  validated(ctx, "walking.mpc", [&] { w.mpc.validate(); });
  validated(ctx, "walking.reference", [&] { w.reference.validate(); });
  // the scheduler's own consistency checks (T_ss + T_ds = T_s, z_com, horizon)
  validated(ctx, "walking", [&] {
    LipmMpc mpc(w.mpc);
    PlanMailbox box(w.mpc.horizon_steps);
    MpcScheduler check(w.scheduler, mpc, w.reference, box);
  });
}

void readCommands(const Ctx& ctx, const YAML::Node& n, CommandsSection& c) {
  const YAML::Node schedule = n && n.IsMap() ? n["schedule"] : YAML::Node();
  if (schedule && schedule.IsSequence())
    for (std::size_t i = 0; i < schedule.size(); ++i)
      if (schedule[i].IsMap() && !schedule[i]["t"])
        fail(ctx, item("commands.schedule", i) + ".t", schedule[i]["t"], "the command's time [s] since poise_rt's start");
  read(ctx, n, "commands", c);
  checkSection(ctx, "commands", c);
  for (std::size_t i = 0; i < c.schedule.size(); ++i) {
    checkSection(ctx, item("commands.schedule", i), c.schedule[i]);
    if (i > 0 && c.schedule[i].t < c.schedule[i - 1].t)
      fail(ctx, item("commands.schedule", i) + ".t", configValueText(c.schedule[i].t),
           "a time ≥ the previous entry's (" + configValueText(c.schedule[i - 1].t) + " s)");
  }
  validated(ctx, "commands.address", [&] { udp::parseIpv4(c.address, "commands.address"); });
}

RtConfig parseTree(const YAML::Node& root, const Ctx& ctx) {
  RtConfig c;
  Mapping top(ctx, root, "");
  readRobot(ctx, top.take("robot"), c.robot);
  if (const YAML::Node controller = top.take("controller")) read(ctx, controller, "controller", c.controller);
  readBus(ctx, top.take("bus"), c.bus);
  readSafety(ctx, top.take("safety"), c.safety);
  readLoop(ctx, top.take("loop"), c.loop);
  readWalking(ctx, top.take("walking"), c.walking);
  readCommands(ctx, top.take("commands"), c.commands);
  top.finish();

  checkAnkleGeometry(ctx, c.robot, c.controller.wbc);
  c.controller.actuator_names = c.robot.actuator_names;
  c.controller.ankle_geometry = c.robot.ankle_geometry;
  validateController(ctx, "controller", c.controller);
  const int n = static_cast<int>(c.robot.actuator_names.size());
  if (c.bus.numActuators() != n)
    fail(ctx, c.bus.kind == BusKind::kCanMit ? "bus.can.motors" : "bus.ethercat.drives",
         std::to_string(c.bus.numActuators()) + " entries",
         "one per robot.actuator_names (" + std::to_string(n) + ")");
  if (std::abs(c.loop.period - c.controller.dt) > 1e-12)
    fail(ctx, "loop.period", std::to_string(c.loop.period), "controller.dt (" + std::to_string(c.controller.dt) + " s)");
  if (c.walking.priority > 0 && c.loop.priority > 0 && c.walking.priority >= c.loop.priority)
    fail(ctx, "walking.priority", std::to_string(c.walking.priority),
         "below loop.priority (" + std::to_string(c.loop.priority) + "): the tick must preempt the MPC thread");
  for (const auto& [name, angle] : c.loop.stand_pose) {
    (void)angle;
    if (std::find(c.robot.actuator_names.begin(), c.robot.actuator_names.end(), name) == c.robot.actuator_names.end())
      fail(ctx, child("loop.stand_pose", name), std::to_string(angle), "a key that is one of robot.actuator_names");
  }
  return c;
}

}  // namespace

namespace {
YAML::Node loadYaml(const std::string& yaml_text, const std::string& origin) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin + ": not valid YAML: " + e.what());
  }
}
}  // namespace

RtConfig parseRtConfig(const std::string& yaml_text, const std::string& origin) {
  Ctx ctx{origin, std::filesystem::absolute(std::filesystem::path(origin)).parent_path()};
  const YAML::Node root = loadYaml(yaml_text, origin);
  if (!root.IsMap()) throw std::invalid_argument(origin + ": expected a mapping with robot, bus, ... at the top level");
  RtConfig c = parseTree(root, ctx);
  c.source_path = std::filesystem::absolute(std::filesystem::path(origin)).lexically_normal().string();
  return c;
}

void readControllerConfig(const std::string& yaml_text, const std::string& origin, const std::string& path,
                          BalanceControllerConfig& config, bool validate) {
  Ctx ctx{origin, std::filesystem::absolute(std::filesystem::path(origin)).parent_path()};
  const YAML::Node root = loadYaml(yaml_text, origin);
  if (root && !root.IsNull() && !root.IsMap())
    fail(ctx, path.empty() ? "(top level)" : path, root, "a mapping of BalanceControllerConfig fields");
  BalanceControllerConfig c = config;
  if (root && !root.IsNull()) read(ctx, root, path, c);
  if (validate) validateController(ctx, path, c);
  config = std::move(c);
}

std::string writeControllerConfig(const BalanceControllerConfig& config) {
  YAML::Emitter e;
  e.SetIndent(2);
  write(e, config);
  return std::string(e.c_str()) + "\n";
}

std::string writeRtConfig(const RtConfig& config) {
  RtConfig c = config;
  if (!c.source_path.empty()) {
    const std::filesystem::path dir = std::filesystem::path(c.source_path).parent_path();
    for (std::string* p : {&c.robot.urdf_path, &c.robot.mjcf_path})
      if (!p->empty()) *p = std::filesystem::path(*p).lexically_relative(dir).string();
  }
  YAML::Emitter e;
  e.SetIndent(2);
  write(e, c);
  return std::string(e.c_str()) + "\n";
}

std::vector<ConfigField> configFields(const BalanceControllerConfig& defaults) {
  std::vector<ConfigField> rows;
  tabulate(defaults, "", rows);
  return rows;
}
std::vector<ConfigField> configFields(const WalkingReferenceConfig& defaults) {
  std::vector<ConfigField> rows;
  tabulate(defaults, "", rows);
  return rows;
}
std::vector<ConfigField> configFields(const LipmMpcConfig& defaults) {
  std::vector<ConfigField> rows;
  tabulate(defaults, "", rows);
  return rows;
}
std::vector<ConfigField> rtSectionFields() {
  std::vector<ConfigField> rows;
  tabulate(RtConfig{}, "", rows);
  // the controller's and the walking references' and MPC's own tables have these
  const auto elsewhere = [](const ConfigField& f) {
    for (const char* prefix : {"controller.", "walking.mpc.", "walking.reference."})
      if (f.path.rfind(prefix, 0) == 0) return true;
    return false;
  };
  rows.erase(std::remove_if(rows.begin(), rows.end(), elsewhere), rows.end());
  return rows;
}

RtConfig loadRtConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return parseRtConfig(text.str(), path);
}

}  // namespace rt
}  // namespace poise
