// The method registry (methods.h): the list, settings, option strings.
#include "core/methods/methods.h"

#include "core/errors.h"
#include "core/methods/entries.h"

#include <cmath>
#include <cstdlib>

namespace bmd {

using methods_detail::g;

bool MethodOption::valid(double v) const {
  if (std::isnan(v)) return false;
  switch (type) {
    case OptionType::Flag: return v == 0 || v == 1;
    case OptionType::Choice: return v >= 0 && v < double(choices.size()) && v == std::floor(v);
    case OptionType::Count:
      if (v != std::floor(v)) return false;
      [[fallthrough]];
    case OptionType::Real: return std::isfinite(v) && (min_closed ? v >= min : v > min) && v <= max;
  }
  return false;
}

std::string MethodOption::range_text() const {
  switch (type) {
    case OptionType::Flag: return "0 or 1";
    case OptionType::Choice: {
      std::string s = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s;
    }
    case OptionType::Count:
    case OptionType::Real:
      if (std::isinf(max)) return (min_closed ? ">= " : "> ") + g(min);
      return std::string("in ") + (min_closed ? "[" : "(") + g(min) + ", " + g(max) + "]";
  }
  return "";
}

const MethodOption* MethodInfo::find(std::string_view key) const {
  for (const auto& o : options)
    if (o.key == key) return &o;
  return nullptr;
}

MethodSettings::MethodSettings(const MethodInfo& m) : method_(&m) {
  values_.reserve(m.options.size());
  for (const auto& o : m.options) values_.push_back(o.default_value);
}

std::string MethodSettings::name() const { return method_ ? method_->name : std::string(); }

bool MethodSettings::has(std::string_view key) const { return method_ && method_->find(key); }

const MethodOption& MethodSettings::option(std::string_view key, std::size_t* index) const {
  if (method_)
    for (std::size_t i = 0; i < method_->options.size(); ++i)
      if (method_->options[i].key == key) {
        if (index) *index = i;
        return method_->options[i];
      }
  throw InvalidArgument("'" + std::string(key) + "' is not an option of " +
                        (method_ ? "--method " + method_->name : std::string("the mesh as loaded (no method)")));
}

double MethodSettings::get(std::string_view key) const {
  std::size_t i = 0;
  option(key, &i);
  return values_[i];
}

bool MethodSettings::is_set(std::string_view key) const { return !std::isnan(get(key)); }

void MethodSettings::set(std::string_view key, double value) {
  std::size_t i = 0;
  const MethodOption& o = option(key, &i);
  if (!o.valid(value))
    throw InvalidArgument("'" + o.key + "' must be " + o.range_text() + " (got " +
                          (o.type == OptionType::Choice || std::isnan(value) ? g(value, 17) : g(value)) + ")");
  values_[i] = value;
  if (!o.replaces.empty()) unset(o.replaces);
}

void MethodSettings::unset(std::string_view key) {
  std::size_t i = 0;
  option(key, &i);
  values_[i] = kUnset;
}

std::string MethodSettings::text(std::string_view key) const {
  std::size_t i = 0;
  const MethodOption& o = option(key, &i);
  const double v = values_[i];
  if (std::isnan(v)) return "";
  if (o.type == OptionType::Choice) return o.choices[std::size_t(v)];
  if (o.type == OptionType::Count || o.type == OptionType::Flag) return std::to_string(static_cast<long long>(v));
  return g(v, 17);
}

void MethodSettings::set_text(std::string_view key, std::string_view text) {
  const MethodOption& o = option(key);
  const std::string t(text);
  if (o.type == OptionType::Choice) {
    for (std::size_t c = 0; c < o.choices.size(); ++c)
      if (o.choices[c] == t) return set(key, double(c));
    throw InvalidArgument("'" + o.key + "' is " + o.range_text() + ", not '" + t + "'");
  }
  if (o.type == OptionType::Flag && (t == "true" || t == "false")) return set(key, t == "true" ? 1 : 0);
  // strtod, not stod: stod throws on a subnormal such as 1e-320, which is a
  // number (set() then says whether it is in range).
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || std::isnan(v))
    throw InvalidArgument("'" + o.key + "': '" + t + "' is not a number");
  if (!std::isfinite(v)) throw InvalidArgument("'" + o.key + "': '" + t + "' is not a finite number");
  set(key, v);
}

bool MethodSettings::operator==(const MethodSettings& other) const {
  if (method_ != other.method_ || values_.size() != other.values_.size()) return false;
  for (std::size_t i = 0; i < values_.size(); ++i) {
    const double a = values_[i], b = other.values_[i];
    if (!(a == b || (std::isnan(a) && std::isnan(b)))) return false;
  }
  return true;
}

std::span<const MethodInfo> methods() {
  // One line per method; the bilateral filter first (the default).
  static const std::vector<MethodInfo> all = [] {
    std::vector<MethodInfo> v;
    v.push_back(methods_detail::bilateral_method());
    v.push_back(methods_detail::laplacian_method());
    v.push_back(methods_detail::taubin_method());
    v.push_back(methods_detail::implicit_method());
    v.push_back(methods_detail::jones_method());
    v.push_back(methods_detail::normal_bilateral_method());
    v.push_back(methods_detail::guided_method());
    v.push_back(methods_detail::sun_method());
    v.push_back(methods_detail::l0_method());
    return v;
  }();
  return all;
}

const MethodInfo* find_method(std::string_view name) {
  for (const auto& m : methods())
    if (m.name == name) return &m;
  return nullptr;
}

std::string method_names_text(const char* separator) {
  std::string s;
  for (const auto& m : methods()) s += (s.empty() ? "" : separator) + m.name;
  return s;
}

const MethodInfo& method(std::string_view name) {
  if (const MethodInfo* m = find_method(name)) return *m;
  throw InvalidArgument("unknown method '" + std::string(name) + "' (one of " + method_names_text() + ")");
}

void apply_options(MethodSettings& settings, std::string_view options) {
  std::size_t pos = 0;
  while (pos < options.size()) {
    std::size_t end = options.find(',', pos);
    if (end == std::string_view::npos) end = options.size();
    const std::string_view item = options.substr(pos, end - pos);
    pos = end + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      // A bare flag name sets it, as on the command line.
      const std::string key(item);
      if (settings.has(key) && settings.method()->find(key)->type == OptionType::Flag) {
        settings.set(key, 1);
        continue;
      }
      throw InvalidArgument("'" + key + "': expected key=value");
    }
    settings.set_text(item.substr(0, eq), item.substr(eq + 1));
  }
}

namespace {

bool differs(const MethodOption& o, double v) {
  return !(v == o.default_value || (std::isnan(v) && std::isnan(o.default_value)));
}

}  // namespace

std::string options_string(const MethodSettings& s) {
  std::string out;
  if (!s.method()) return out;
  for (std::size_t i = 0; i < s.method()->options.size(); ++i) {
    const MethodOption& o = s.method()->options[i];
    // An option unset on top of a default cannot be written as key=value.
    if (!differs(o, s.values()[i]) || std::isnan(s.values()[i])) continue;
    out += (out.empty() ? "" : ",") + o.key + "=" + s.text(o.key);
  }
  return out;
}

std::vector<MethodSettings> settings_grid(const MethodInfo& method,
                                          const std::vector<std::pair<std::string, std::vector<double>>>& axes) {
  std::vector<MethodSettings> out{MethodSettings(method)};
  for (const auto& [key, values] : axes) {
    std::vector<MethodSettings> next;
    for (const MethodSettings& s : out)
      for (double v : values) {
        next.push_back(s);
        next.back().set(key, v);
      }
    out = std::move(next);
  }
  return out;
}

std::string command_options(const MethodSettings& s, bool with_method) {
  std::string out;
  if (!s.method()) return out;
  if (with_method) out += " --method " + s.method()->name;
  for (std::size_t i = 0; i < s.method()->options.size(); ++i) {
    const MethodOption& o = s.method()->options[i];
    const double v = s.values()[i];
    if (!differs(o, v) || std::isnan(v)) continue;
    if (o.type == OptionType::Flag) {
      if (v == 1) out += " --" + o.key;
      continue;  // a flag's default is 0: nothing to write for 0
    }
    out += " --" + o.key + " " + s.text(o.key);
  }
  return out;
}

}  // namespace bmd
