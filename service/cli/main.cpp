// The `annulus` command: dispatches to the registered subcommands.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

#include "annulus/core/error.hpp"
#include "annulus/version.hpp"
#include "cli/command.hpp"

namespace annulus::cli {

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> commands;
  return commands;
}

Registrar::Registrar(Command c) { registry().emplace(c.name, std::move(c)); }

Args::Args(std::vector<std::string> argv, std::vector<std::string> valueFlags,
           std::vector<std::string> boolFlags)
    : original_(argv) {
  auto contains = [](const std::vector<std::string>& v, const std::string& s) {
    for (const auto& x : v)
      if (x == s) return true;
    return false;
  };
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string name = a.substr(2), val;
      bool hasInlineValue = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        val = name.substr(eq + 1);
        name = name.substr(0, eq);
        hasInlineValue = true;
      }
      if (contains(valueFlags, name)) {
        if (!hasInlineValue) {
          if (i + 1 >= argv.size()) throw InputError("--" + name, "flag needs a value");
          val = argv[++i];
        }
        flags_.emplace(name, val);
      } else if (contains(boolFlags, name) || name == "help") {
        if (hasInlineValue) throw InputError("--" + name, "flag takes no value");
        flags_.emplace(name, "");
      } else {
        std::string known;
        for (const auto& f : valueFlags) known += " --" + f;
        for (const auto& f : boolFlags) known += " --" + f;
        throw InputError("--" + name, "unknown flag; known:" + (known.empty() ? " none" : known));
      }
    } else {
      positionals_.push_back(a);
    }
  }
}

bool Args::has(const std::string& flag) const { return flags_.count(flag) > 0; }

std::optional<std::string> Args::value(const std::string& flag) const {
  auto it = flags_.find(flag);
  if (it == flags_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> Args::values(const std::string& flag) const {
  std::vector<std::string> out;
  auto [b, e] = flags_.equal_range(flag);
  for (auto it = b; it != e; ++it) out.push_back(it->second);
  return out;
}

std::string Args::require(const std::string& flag) const {
  auto v = value(flag);
  if (!v) throw InputError("--" + flag, "required flag is missing");
  return *v;
}

std::optional<double> Args::number(const std::string& flag, double lo, double hi) const {
  const auto text = value(flag);
  if (!text) return std::nullopt;
  const double v = parseNumber("--" + flag, *text);
  if (!(v >= lo && v <= hi))
    throw InputError("--" + flag, "value " + formatNumber(v) + " is outside the allowed range [" +
                                      formatNumber(lo) + ", " + formatNumber(hi) + "]");
  return v;
}

int parseJobs(const Args& args) {
  if (auto j = args.value("jobs")) {
    char* end = nullptr;
    const long n = std::strtol(j->c_str(), &end, 10);
    if (end == j->c_str() || *end != '\0' || n < 1 || n > 1024)
      throw InputError("--jobs", "value '" + *j + "' must be an integer in [1, 1024]");
    return static_cast<int>(n);
  }
  return 1;
}

std::string Args::positional(std::size_t i, const std::string& name) const {
  if (i >= positionals_.size()) throw InputError(name, "required argument is missing");
  return positionals_[i];
}

}  // namespace annulus::cli

namespace {
void printUsage() {
  std::cerr << "annulus " << annulus::kVersion << " (" << annulus::gitCommit()
            << "): drill-string / drilling-fluid FSI engine and advisory service\n\n"
            << "usage: annulus <command> [args]   (annulus <command> --help for details)\n\n";
  for (const auto& [name, c] : annulus::cli::registry())
    std::cerr << "  " << c.usage << "\n      " << c.summary << "\n";
}
}  // namespace

int main(int argc, char** argv) {
  using namespace annulus::cli;
  if (argc < 2) {
    printUsage();
    return kExitBadInput;
  }
  std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    printUsage();
    return kExitOk;
  }
  if (name == "--version") {
    std::cout << annulus::kVersion << " " << annulus::gitCommit() << "\n";
    return kExitOk;
  }
  auto it = registry().find(name);
  if (it == registry().end()) {
    std::cerr << "annulus: unknown command '" << name << "'\n";
    printUsage();
    return kExitBadInput;
  }
  const Command& cmd = it->second;
  try {
    Args args(std::vector<std::string>(argv + 2, argv + argc), cmd.valueFlags, cmd.boolFlags);
    if (args.has("help")) {
      std::cout << "usage: " << cmd.usage << "\n\n" << cmd.summary << "\n";
      return kExitOk;
    }
    return cmd.run(args);
  } catch (const annulus::InputError& e) {
    for (const auto& p : e.problems())
      std::cerr << "error: " << (p.path.empty() ? "" : p.path + ": ") << p.message << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailure;
  }
}
