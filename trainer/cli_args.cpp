#include "trainer/cli_args.h"

#include <cstdio>
#include <limits>
#include <sstream>

namespace langground::trainer {

ArgParser::ArgParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

ArgParser& ArgParser::flag(const std::string& name, const std::string& value_name,
                           const std::string& help, const std::string& default_value,
                           bool required) {
  specs_.push_back({name, value_name, help, default_value, required, false});
  return *this;
}

ArgParser& ArgParser::toggle(const std::string& name, const std::string& help) {
  specs_.push_back({name, "", help, "", false, true});
  return *this;
}

const ArgParser::Spec& ArgParser::spec(const std::string& name) const {
  for (const Spec& s : specs_)
    if (s.name == name) return s;
  throw std::logic_error(command_ + ": flag --" + name + " was never declared");
}

bool ArgParser::parse(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    if (arg.rfind("--", 0) != 0)
      throw UsageError("unexpected argument '" + arg + "' (flags look like --name value)");
    std::string name = arg.substr(2), value;
    bool inline_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    const Spec* s = nullptr;
    for (const Spec& c : specs_)
      if (c.name == name) s = &c;
    if (!s) throw UsageError("unknown flag --" + name);
    if (s->toggle) {
      if (inline_value) throw UsageError("flag --" + name + " takes no value");
      value = "1";
    } else if (!inline_value) {
      if (i + 1 >= argc) throw UsageError("flag --" + name + " needs a value <" + s->value_name + ">");
      value = argv[++i];
    }
    values_[name] = value;
  }
  for (const Spec& s : specs_)
    if (s.required && !values_.count(s.name))
      throw UsageError("missing required flag --" + s.name + " <" + s.value_name + ">");
  return true;
}

std::string ArgParser::help() const {
  std::ostringstream out;
  out << "usage: langground-train " << command_ << " [flags]\n\n" << summary_ << "\n\nflags:\n";
  for (const Spec& s : specs_) {
    std::string left = "  --" + s.name + (s.toggle ? "" : " <" + s.value_name + ">");
    out << left;
    out << std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') << s.help;
    if (s.required) out << " (required)";
    else if (!s.default_value.empty()) out << " (default " << s.default_value << ")";
    out << "\n";
  }
  out << "  --help                    this text\n";
  return out.str();
}

bool ArgParser::has(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

std::string ArgParser::str(const std::string& name) const {
  const Spec& s = spec(name);
  auto it = values_.find(name);
  return it != values_.end() ? it->second : s.default_value;
}

int64_t ArgParser::integer(const std::string& name) const {
  const std::string v = str(name);
  try {
    size_t used = 0;
    long long x = std::stoll(v, &used);
    if (used == v.size()) return x;
  } catch (const std::exception&) {
  }
  throw UsageError("flag --" + name + " needs an integer, got '" + v + "'");
}

int ArgParser::int32(const std::string& name) const {
  const int64_t x = integer(name);
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    throw UsageError("flag --" + name + " is out of range: " + std::to_string(x) + " (an int holds " +
                     std::to_string(std::numeric_limits<int>::min()) + " to " +
                     std::to_string(std::numeric_limits<int>::max()) + ")");
  return static_cast<int>(x);
}

uint64_t ArgParser::unsigned_integer(const std::string& name) const {
  const std::string v = str(name);
  try {
    size_t used = 0;
    if (!v.empty() && v[0] != '-') {
      unsigned long long x = std::stoull(v, &used);
      if (used == v.size()) return x;
    }
  } catch (const std::exception&) {
  }
  throw UsageError("flag --" + name + " needs a non-negative integer, got '" + v + "'");
}

double ArgParser::number(const std::string& name) const {
  const std::string v = str(name);
  try {
    size_t used = 0;
    double x = std::stod(v, &used);
    if (used == v.size()) return x;
  } catch (const std::exception&) {
  }
  throw UsageError("flag --" + name + " needs a number, got '" + v + "'");
}

bool ArgParser::on(const std::string& name) const {
  const Spec& s = spec(name);
  if (!s.toggle) throw std::logic_error(command_ + ": --" + name + " is not a switch");
  return values_.count(name) > 0;
}

}  // namespace langground::trainer

namespace langground::trainer {
int guarded_main(const std::string& command, int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "langground-train %s: error: %s\n(see langground-train %s --help)\n",
                 command.c_str(), e.what(), command.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nlangground-train %s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
}  // namespace langground::trainer
