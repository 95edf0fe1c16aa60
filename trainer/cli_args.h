// Flag parsing shared by the langground-train subcommands: --name value or --name=value,
// switches without a value, --help. An unknown flag or a bad value throws UsageError, which the
// dispatcher reports and turns into exit status 2.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace langground::trainer {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class ArgParser {
 public:
  ArgParser(std::string command, std::string summary);

  // A flag with a value; `default_value` empty + required = must be given.
  ArgParser& flag(const std::string& name, const std::string& value_name, const std::string& help,
                  const std::string& default_value = "", bool required = false);
  ArgParser& required(const std::string& name, const std::string& value_name,
                      const std::string& help) {
    return flag(name, value_name, help, "", true);
  }
  ArgParser& toggle(const std::string& name, const std::string& help);

  // Returns false when --help was given (the help text has been printed to stdout).
  bool parse(int argc, char** argv);

  std::string help() const;
  bool has(const std::string& name) const;  // given on the command line
  std::string str(const std::string& name) const;
  int64_t integer(const std::string& name) const;
  int int32(const std::string& name) const;  // integer() that must also fit an int
  uint64_t unsigned_integer(const std::string& name) const;
  double number(const std::string& name) const;
  bool on(const std::string& name) const;

 private:
  struct Spec {
    std::string name, value_name, help, default_value;
    bool required = false, toggle = false;
  };
  const Spec& spec(const std::string& name) const;

  std::string command_, summary_;
  std::vector<Spec> specs_;
  std::map<std::string, std::string> values_;
};

}  // namespace langground::trainer

namespace langground::trainer {
// Runs a subcommand body: UsageError -> message + exit status 2, any other exception ->
// message + exit status 1.
int guarded_main(const std::string& command, int (*body)(int, char**), int argc, char** argv);
}  // namespace langground::trainer
