// Argument parsing and the subcommand registry for `choreo`.
#include "apps/cli.h"

#include <cmath>
#include <iostream>
#include <sstream>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace choreo::cli {

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  opts_.push_back({name, "", help, "", true});
  return *this;
}
Args& Args::option(const std::string& name, const std::string& metavar, const std::string& help,
                   const std::string& default_value) {
  opts_.push_back({name, metavar, help, default_value, false});
  return *this;
}
Args& Args::positional(const std::string& metavar, const std::string& help, bool many, bool required) {
  pos_.push_back({metavar, help, many, required});
  return *this;
}

std::string Args::usage() const {
  std::ostringstream os;
  os << "usage: choreo " << command_;
  if (!opts_.empty()) os << " [options]";
  for (const Pos& p : pos_) os << ' ' << (p.required ? "" : "[") << p.metavar << (p.many ? "..." : "") << (p.required ? "" : "]");
  os << "\n\n" << synopsis_ << "\n";
  if (!pos_.empty()) {
    os << "\narguments:\n";
    for (const Pos& p : pos_) os << "  " << p.metavar << "\n      " << p.help << "\n";
  }
  os << "\noptions:\n";
  for (const Opt& o : opts_) {
    os << "  " << o.name << (o.is_flag ? "" : " " + o.metavar) << "\n      " << o.help;
    if (!o.def.empty()) os << " (default: " << o.def << ")";
    os << "\n";
  }
  os << "  --help\n      show this help\n";
  return os.str();
}

bool Args::parse(const std::vector<std::string>& argv) {
  try {
    if (!parse_impl(argv)) return false;
    if (sets_threads_) {
      const int n = get_int("--threads", 1, 256);
#ifdef _OPENMP
      omp_set_num_threads(n);
#else
      (void)n;  // a build without OpenMP runs on one thread whatever is asked
#endif
    }
    return true;
  } catch (const UsageError& e) {
    throw UsageError(std::string(e.what()) + "\n\n" + usage());
  }
}

bool Args::parse_impl(const std::vector<std::string>& argv) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << usage();
      return false;
    }
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a, inline_value;
      bool has_inline = false;
      if (auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq);
        inline_value = a.substr(eq + 1);
        has_inline = true;
      }
      const Opt* found = nullptr;
      for (const Opt& o : opts_)
        if (o.name == name) found = &o;
      if (!found) throw UsageError("unknown option '" + name + "'");
      if (found->is_flag) {
        if (has_inline) throw UsageError("option '" + name + "' takes no value");
        values_[name] = "1";
      } else if (has_inline) {
        values_[name] = inline_value;
      } else {
        if (i + 1 >= argv.size()) throw UsageError("option '" + name + "' needs a value (" + found->metavar + ")");
        values_[name] = argv[++i];
      }
    } else {
      pos_values_.push_back(a);
    }
  }
  // Check positional counts.
  size_t min_needed = 0;
  bool many = false;
  for (const Pos& p : pos_) {
    if (p.required) min_needed++;
    many = many || p.many;
  }
  if (pos_values_.size() < min_needed) throw UsageError("missing argument " + pos_[pos_values_.size()].metavar);
  if (!many && pos_values_.size() > pos_.size()) throw UsageError("unexpected argument '" + pos_values_[pos_.size()] + "'");
  return true;
}

Args& Args::threads(const std::string& default_value, const std::string& help) {
  sets_threads_ = true;
  return option("--threads", "N", help, default_value);
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

std::string Args::get(const std::string& name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second;
  for (const Opt& o : opts_)
    if (o.name == name) return o.def;
  throw std::logic_error("Args::get: undeclared option " + name);
}

int Args::get_int(const std::string& name, int lo, int hi) const {
  const std::string v = get(name);
  size_t used = 0;
  long x = 0;
  try {
    x = std::stol(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty()) throw UsageError("option " + name + ": '" + v + "' is not an integer");
  if (x < lo || x > hi)
    throw UsageError("option " + name + ": " + v + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

double Args::get_double(const std::string& name, double lo, double hi) const {
  const std::string v = get(name);
  size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || !std::isfinite(x)) throw UsageError("option " + name + ": '" + v + "' is not a number");
  if (x < lo || x > hi) {
    std::ostringstream os;
    os << "option " << name << ": " << v << " is out of range [" << lo << ", " << hi << "]";
    throw UsageError(os.str());
  }
  return x;
}

}  // namespace choreo::cli
