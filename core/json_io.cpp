#include "core/json_io.hpp"

#include <cmath>
#include <set>

#include "core/validation.hpp"

namespace ph {
namespace {

constexpr std::size_t kMaxDepth = 256;

const char* type_name(const Json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

// A JSON string literal of s, cut to about `limit` characters (escapes keep it on one line).
std::string quoted(const std::string& s, std::size_t limit = 40) {
  const std::string q = Json(s.size() > limit ? s.substr(0, limit) : s).dump(-1, ' ', true, Json::error_handler_t::replace);
  return s.size() > limit ? q.substr(0, q.size() - 1) + "...\"" : q;
}

void dump_into(const OrderedJson& j, int indent, std::string& out) {
  const std::string pad(indent, ' '), inner(indent + 2, ' ');
  const auto flat = [](const OrderedJson& a) {
    for (const OrderedJson& e : a)
      if (e.is_array() || e.is_object()) return false;
    return true;
  };
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out += (first ? "" : ",\n") + inner + OrderedJson(it.key()).dump() + ": ";
      dump_into(it.value(), indent + 2, out);
      first = false;
    }
    out += "\n" + pad + "}";
  } else if (j.is_array() && !flat(j)) {
    out += "[\n";
    for (std::size_t k = 0; k < j.size(); ++k) {
      out += (k ? ",\n" : "") + inner;
      dump_into(j[k], indent + 2, out);
    }
    out += "\n" + pad + "]";
  } else if (j.is_array()) {
    out += "[";
    for (std::size_t k = 0; k < j.size(); ++k) out += (k ? ", " : "") + j[k].dump();
    out += "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

Result<Json> parse_json_text(const std::string& text, const std::string& source) {
  const auto fail = [&](const std::string& why) { return Error{"", "", "invalid JSON in " + source + ": " + why}; };
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos) return fail("a NUL byte at offset " + std::to_string(nul));
  std::vector<std::set<std::string>> keys;  // the keys seen in each open object
  std::string problem;
  const Json::parser_callback_t cb = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (!problem.empty()) return false;
    if (static_cast<std::size_t>(depth) > kMaxDepth) {
      problem = "nested deeper than " + std::to_string(kMaxDepth) + " levels";
      return false;
    }
    if (event == Json::parse_event_t::object_start) keys.emplace_back();
    if (event == Json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == Json::parse_event_t::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second)
      problem = "duplicate key " + quoted(parsed.get<std::string>());
    return true;
  };
  Json j;
  try {
    j = Json::parse(text, cb);
  } catch (const Json::exception& e) {  // parse errors, and number overflow (1e999)
    std::string what = e.what();       // "[json.exception.parse_error.101] parse error at line 1, ..."
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    return fail(what);
  }
  if (!problem.empty()) return fail(problem);
  return j;
}

std::string show(const Json& j) {
  if (j.is_string()) return quoted(j.get<std::string>());
  if (j.is_array() || j.is_object()) {
    // render at most a few levels: a deep value would otherwise recurse as deep as it is nested
    std::string s = j.is_array() ? "[" : "{";
    std::size_t k = 0;
    for (auto it = j.begin(); it != j.end() && s.size() < 60; ++it, ++k) {
      if (k) s += ",";
      if (j.is_object()) s += quoted(it.key(), 20) + ":";
      const Json& e = *it;
      s += e.is_array() ? (e.empty() ? "[]" : "[...]") : e.is_object() ? (e.empty() ? "{}" : "{...}") : show(e);
    }
    if (k < j.size()) s += ",...";
    return s + (j.is_array() ? "]" : "}");
  }
  return j.dump();
}

std::optional<Error> check_fields(const Json& j, const std::string& path, const std::vector<std::string>& allowed,
                                  const std::vector<std::string>& required) {
  const std::string prefix = path.empty() ? "" : path + ".";
  if (!j.is_object())
    return Error{path.empty() ? "(input)" : path, show(j), std::string("must be a JSON object, not ") + type_name(j)};
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const std::string& a : allowed) known = known || it.key() == a;
    if (!known) {
      const std::string key = quoted(it.key());
      return Error{prefix + key.substr(1, key.size() - 2), "", "unknown field (expected " + list + ")"};
    }
  }
  for (const std::string& r : required)
    if (!j.contains(r)) return Error{prefix + r, "", "is required"};
  return std::nullopt;
}

Result<double> read_number(const Json& j, const std::string& path) {
  if (!j.is_number()) return Error{path, show(j), std::string("must be a number, not ") + type_name(j)};
  const double v = j.get<double>();
  if (!std::isfinite(v)) return Error{path, format_number(v), "must be a finite number"};
  return v;
}

namespace {
template <int N>
Result<std::array<double, N>> read_array(const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != N) return Error{path, show(j), "must be an array of " + std::to_string(N) + " numbers"};
  std::array<double, N> v{};
  for (int k = 0; k < N; ++k) {
    Result<double> x = read_number(j[k], path + "[" + std::to_string(k) + "]");
    if (!x) return x.error();
    v[k] = *x;
  }
  return v;
}
}  // namespace

Result<Vec3> read_vec3(const Json& j, const std::string& path) {
  Result<std::array<double, 3>> a = read_array<3>(j, path);
  if (!a) return a.error();
  return Vec3((*a)[0], (*a)[1], (*a)[2]);
}

Result<Quat> read_quat(const Json& j, const std::string& path) {
  Result<std::array<double, 4>> a = read_array<4>(j, path);
  if (!a) return a.error();
  return Quat{(*a)[0], (*a)[1], (*a)[2], (*a)[3]};
}

Result<std::vector<Vec3>> read_points(const Json& j, const std::string& path) {
  if (!j.is_array()) return Error{path, show(j), std::string("must be an array of [x, y, z] points, not ") + type_name(j)};
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < j.size(); ++k) {
    Result<Vec3> v = read_vec3(j[k], path + "[" + std::to_string(k) + "]");
    if (!v) return v.error();
    out.push_back(*v);
  }
  return out;
}

OrderedJson vec_json(const Vec3& v) { return OrderedJson::array({v.x(), v.y(), v.z()}); }
OrderedJson quat_json(const Quat& q) { return OrderedJson::array({q.w, q.x, q.y, q.z}); }

bool all_finite(const OrderedJson& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object())
    for (const OrderedJson& e : j)
      if (!all_finite(e)) return false;
  return true;
}

std::string dump_pretty(const OrderedJson& j) {
  std::string out;
  dump_into(j, 0, out);
  return out;
}

}  // namespace ph
