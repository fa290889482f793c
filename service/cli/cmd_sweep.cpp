// `annulus sweep SWEEP.yaml --out DIR [--jobs N] [--fidelity ..] [--fluid-model ..] [--list]`: one
// of the study's sweeps (models/scenarios/sweeps/, PHYSICS.md sec. 8) run point by point. The sweep
// file names a base scenario, one operating-point key and its values; each point is a child process
// of this binary (`simulate BASE --set KEY=V --out DIR/point-NN-V`, or `modal BASE --set KEY=V
// --json`), so a point is exactly the run a user would type and one crashing point cannot take the
// others down. Everything is validated before the first child starts; a point whose summary.json
// is for the same scenario (scenario_hash) is not run again, so a killed sweep resumes. Writes
// DIR/sweep.json, DIR/sweep.csv and one SVG per quantity against the swept value.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

#include "annulus/core/error.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/rom/operating_point.hpp"
#include "cli/command.hpp"
#include "jobs/slurm.hpp"

extern char** environ;

namespace annulus::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ordered_json = nlohmann::ordered_json;

enum class SweepMode { Simulate, Modal };

struct SweepFile {
  std::string name;
  fs::path base;  // as the children get it: relative to the sweep file's folder, resolved
  std::string key;
  std::vector<double> values;
  std::vector<std::size_t> valueFields;  // values[i] is the file's values[valueFields[i]]
  SweepMode mode = SweepMode::Simulate;
  std::string study;
  bool pointsCheckable = false;  // base and key are good: each point's scenario can be checked
};

const std::vector<std::string> kSweepFields = {"name", "base", "key", "values", "mode", "study"};

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::vector<std::string> operatingPointKeys() {
  std::vector<std::string> keys;
  for (const auto& f : rom::operatingPointFields()) keys.emplace_back(f.key);
  return keys;
}

// The sweep file's own schema, every problem into `problems` (a file that is no YAML mapping
// throws at once).
SweepFile loadSweepFile(const std::string& path, ProblemList& problems) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open sweep file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap())
    throw InputError(path, "a sweep file is a YAML mapping of the keys " + join(kSweepFields, ", ") + "; got " +
                               describe(root));
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(kSweepFields.begin(), kSweepFields.end(), k) == kSweepFields.end())
      problems.add(k, "unknown key; known keys of a sweep file: " + join(kSweepFields, ", "));
  }
  auto scalar = [&](const std::string& field, bool required, const std::string& what) -> std::optional<std::string> {
    const YAML::Node n = root[field];
    if (!n.IsDefined() || n.IsNull()) {
      if (required) problems.add(field, "required key is missing (" + what + ")");
      return std::nullopt;
    }
    if (!n.IsScalar() || n.Scalar().empty()) {
      problems.add(field, "expected " + what + ", got " + describe(n));
      return std::nullopt;
    }
    return n.Scalar();
  };

  SweepFile f;
  f.name = scalar("name", true, "the sweep's name").value_or("");
  f.study = scalar("study", false, "text: what the study reports").value_or("");
  if (const auto base = scalar("base", true, "the scenario file it varies, relative to the sweep file")) {
    const fs::path p = fs::path(*base).is_absolute() ? fs::path(*base) : fs::path(path).parent_path() / *base;
    f.base = p.lexically_normal();
    std::error_code ec;
    f.pointsCheckable = fs::is_regular_file(f.base, ec);
    if (!f.pointsCheckable)
      problems.add("base", "value '" + *base + "' names no scenario file (looked for " + f.base.string() + ")");
  }
  const std::vector<std::string> keys = operatingPointKeys();
  if (const auto key = scalar("key", true, "an operating-point key: " + join(keys, " | "))) {
    f.key = *key;
    if (rom::operatingPointFieldIndex(f.key) < 0) {
      f.pointsCheckable = false;
      problems.add("key", "value '" + f.key + "' is not an operating-point key; did you mean '" +
                              rom::closestOperatingPointKey(f.key) + "'? (allowed " + join(keys, " | ") + ")");
    }
  } else {
    f.pointsCheckable = false;
  }
  if (const auto mode = scalar("mode", false, "simulate | modal")) {
    if (*mode == "modal")
      f.mode = SweepMode::Modal;
    else if (*mode != "simulate")
      problems.add("mode", "value '" + *mode + "' is not allowed; allowed simulate | modal");
  }
  const YAML::Node values = root["values"];
  if (!values.IsDefined() || values.IsNull()) {
    problems.add("values", "required key is missing (a non-empty list of numbers in the key's unit)");
  } else if (!values.IsSequence() || values.size() == 0) {
    problems.add("values", "expected a non-empty list of numbers in the key's unit, got " +
                               (values.IsSequence() ? std::string("an empty list") : describe(values)));
  } else {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::string field = "values[" + std::to_string(i) + "]";
      if (!values[i].IsScalar()) {
        problems.add(field, "expected a number, got " + describe(values[i]));
        continue;
      }
      try {
        const double v = parseNumber(field, values[i].Scalar());
        for (std::size_t j = 0; j < f.values.size(); ++j)
          if (f.values[j] == v) problems.add(field, "value " + formatNumber(v) + " repeats an earlier value");
        f.values.push_back(v);
        f.valueFields.push_back(i);
      } catch (const InputError& e) {
        for (const auto& p : e.problems()) problems.add(p.path, p.message + " (a finite number in the key's unit)");
      }
    }
  }
  return f;
}

// One point of the sweep: the scenario its child runs, and what became of it.
struct Point {
  std::size_t index = 0;  // 1-based, in the sweep file's order
  double value = 0.0;
  std::string valueText;  // what --set gets (reads back to `value`), so the child's scenario is this one
  fs::path dir;
  std::string scenarioHash;   // of the scenario as the child runs it (override and fidelity applied)
  bool wet = false;
  std::vector<std::string> argv;
  // Outcome.
  std::string status = "to run";  // ok | resumed | failed
  std::string error;
  double wall_s = 0.0;
  std::vector<std::pair<std::string, double>> results;
  std::vector<std::string> modeKinds;
};

struct Settings {
  std::string sweepPath;
  std::optional<std::string> outDir;
  std::string fidelity = "as_given", fluidModel = "two-way";  // simulate sweeps; given to every child
  int jobs = 1;
};

// A value as --set gets it and as a folder name shows it: whole numbers in full (500000, not
// 5e+05), the rest in the shortest form that reads back to the same double.
std::string valueText(double v) {
  if (v == 0) return "0";  // -0 too
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
  }
  return formatNumber(v);
}

std::string dirName(std::size_t index, std::size_t count, const std::string& valueText) {
  const std::size_t width = std::max<std::size_t>(2, std::to_string(count).size());
  std::string n = std::to_string(index);
  if (n.size() < width) n.insert(0, width - n.size(), '0');
  std::string v;
  for (char c : valueText) v += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ? c : '_';
  return "point-" + n + "-" + v;
}

// Every point's scenario, checked up front: an override out of the scenario's range is reported
// (for all points at once, with the sweep file's own problems) before any child runs.
std::vector<Point> planPoints(const SweepFile& f, const Settings& set, ProblemList& problems) {
  Scenario base;
  try {
    base = loadScenarioFile(f.base.string());
  } catch (const InputError& e) {
    for (const auto& p : e.problems()) problems.add("base (" + f.base.string() + "): " + p.path, p.message);
    return {};
  }
  const Fidelity fidelity = parseFidelity(set.fidelity);
  const fs::path out = set.outDir.value_or("DIR");
  const std::string exe = jobs::selfExecutable();
  std::vector<Point> points;
  bool keyProblemSeen = false;
  for (std::size_t i = 0; i < f.values.size(); ++i) {
    Point p;
    p.index = i + 1;
    p.value = f.values[i];
    p.valueText = valueText(p.value);
    p.dir = out / dirName(p.index, f.values.size(), p.valueText);
    const std::string setArg = f.key + "=" + p.valueText;
    try {
      const Args overrides({"--set", setArg}, {"set"}, {});
      const Scenario s = applyFidelity(applyScenarioOverrides(base, overrides, f.base.string()), fidelity);
      p.scenarioHash = scenarioHash(s);
      p.wet = s.fluid.has_value();
    } catch (const InputError& e) {
      for (const auto& pr : e.problems()) {
        // "--set KEY: ..." is about the key on this base (a fluid key on a dry scenario): once.
        if (pr.path.rfind("--set ", 0) == 0) {
          if (!keyProblemSeen) problems.add("key", f.key + ": " + pr.message + " (base " + f.base.string() + ")");
          keyProblemSeen = true;
        } else {
          problems.add("values[" + std::to_string(f.valueFields[i]) + "]",
                       setArg + ": " + (pr.path.empty() ? "" : pr.path + ": ") + pr.message);
        }
      }
    }
    if (f.mode == SweepMode::Simulate) {
      p.argv = {exe, "simulate", f.base.string(), "--set", setArg, "--out", p.dir.string(),
                "--fidelity", set.fidelity, "--fluid-model", set.fluidModel};
    } else {
      p.argv = {exe, "modal", f.base.string(), "--set", setArg, "--json"};
    }
    points.push_back(std::move(p));
  }
  return points;
}

// A simulate point is finished when its summary.json is of the same scenario and fluid model;
// returns why not otherwise ("" when it is).
std::string unfinishedReason(const Point& p, const Settings& set) {
  const fs::path summary = p.dir / "summary.json";
  std::error_code ec;
  if (!fs::exists(summary, ec)) return "no summary.json";
  std::string got, fm;
  try {
    std::ifstream in(summary);
    const nlohmann::json j = nlohmann::json::parse(in);
    got = j.at("scenario_hash").get<std::string>();
    fm = j.at("solver").at("fluid_model").get<std::string>();
  } catch (const std::exception&) {
    return "summary.json is not a readable summary (scenario_hash, solver.fluid_model)";
  }
  if (got != p.scenarioHash) return "summary.json is for scenario " + got + ", not " + p.scenarioHash;
  const bool twoWay = fm.rfind("two-way", 0) == 0;
  if (p.wet && twoWay != (parseFluidModel(set.fluidModel) == FluidCoupling::TwoWay))
    return "summary.json is of fluid model '" + fm + "'";
  return "";
}

// The quantities a simulate point reports, by their summary.json location (CONTRACTS.md); the
// column name carries the unit.
struct Quantity {
  const char* column;
  const char* pointer;
  const char* label;
};
const std::vector<Quantity> kSimulateQuantities = {
    {"friction_torque_Nm_mean", "/friction_torque_Nm/mean", "friction torque, window mean (N m)"},
    {"drive_torque_Nm_mean", "/drive_torque_Nm/mean", "drive torque, window mean (N m)"},
    {"contact_force_N_mean", "/contact_force_N/mean", "contact force, window mean (N)"},
    {"deviation_angle_deg_mean", "/deviation_angle_deg/mean", "deviation angle, window mean (deg, + right)"},
    {"lateral_displacement_m_mean", "/lateral_displacement_m/mean", "lateral displacement, window mean (m)"},
    {"sfed_J_per_m", "/sfed_J_per_m", "SFED (J/m)"},
    {"tree_J", "/tree_J", "TREE (J)"},
    {"kinetic_energy_J_max", "/kinetic_energy_J/max", "kinetic energy, window max (J)"},
    {"coupling_mean_iterations_per_step", "/coupling/mean_iterations_per_step",
     "coupling iterations per step, mean (two-way only)"},
};

double numberAt(const nlohmann::json& j, const char* pointer) {
  const nlohmann::json::json_pointer ptr(pointer);
  return j.contains(ptr) && j.at(ptr).is_number() ? j.at(ptr).get<double>() : std::nan("");
}

// Reads a finished point's figures; false (with p.error) when its output is not what it should be.
bool collectResults(Point& p, SweepMode mode) {
  const fs::path file = p.dir / (mode == SweepMode::Simulate ? "summary.json" : "modal.json");
  p.results.clear();
  p.modeKinds.clear();
  try {
    std::ifstream in(file);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (mode == SweepMode::Simulate) {
      for (const Quantity& q : kSimulateQuantities) p.results.emplace_back(q.column, numberAt(j, q.pointer));
      if (!(p.wall_s > 0)) p.wall_s = numberAt(j, "/solver/wall_time_s");  // resumed: the earlier run's
      return true;
    }
    // Modal: the wet frequencies (dry where the base has no fluid) of every mode the scenario asks for.
    const std::string which = p.wet ? "wet" : "dry";
    for (const auto& m : j.at("modes")) {
      const std::string hz = which + "_Hz";
      p.results.emplace_back("mode_" + std::to_string(m.at("mode").get<int>()) + "_" + hz,
                             m.contains(hz) && m[hz].is_number() ? m[hz].get<double>() : std::nan(""));
      p.modeKinds.push_back(m.value(which + "_kind", std::string("?")));
    }
    return true;
  } catch (const std::exception& e) {
    p.error = "its " + file.string() + " is not readable: " + e.what();
    return false;
  }
}

// The last line a failed child wrote to stderr (progress lines end in \r, not \n).
std::string lastStderrLine(const fs::path& log) {
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::string last, cur;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!cur.empty()) last = cur;
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) last = cur;
  if (const auto e = last.find("error:"); e != std::string::npos) last = last.substr(e);
  return last;
}

std::string shellQuoted(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789_-+=./:,") == std::string::npos;
    out += (out.empty() ? "" : " ") + (plain ? a : "'" + a + "'");
  }
  return out;
}

// The child runs without a shell, its stdout and stderr in files of its point's folder, and it is
// sent SIGTERM if the sweep dies (a killed sweep leaves no runs behind to race its rerun). A
// multi-job sweep gives each child one OpenMP thread: the cores are shared by process.
pid_t startChild(Point& p, SweepMode mode, int jobs) {
  std::error_code ec;
  fs::create_directories(p.dir, ec);
  if (ec) {
    p.error = "cannot create " + p.dir.string() + ": " + ec.message();
    return -1;
  }
  if (mode == SweepMode::Simulate) fs::remove(p.dir / "summary.json", ec);  // a stale one must not count
  const std::string outPath = (p.dir / (mode == SweepMode::Simulate ? "stdout.log" : "modal.json")).string();
  const std::string errPath = (p.dir / "stderr.log").string();
  const int outFd = open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int errFd = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int inFd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  auto closeAll = [&] {
    for (int fd : {outFd, errFd, inFd})
      if (fd >= 0) close(fd);
  };
  if (outFd < 0 || errFd < 0 || inFd < 0) {
    p.error = "cannot open the logs in " + p.dir.string() + ": " + std::strerror(errno);
    closeAll();
    return -1;
  }
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e)
    if (jobs == 1 || std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0) env.emplace_back(*e);
  if (jobs > 1) env.emplace_back("OMP_NUM_THREADS=1");
  std::vector<char*> argv, envp;
  for (auto& a : p.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    dup2(inFd, STDIN_FILENO);
    dup2(outFd, STDOUT_FILENO);
    dup2(errFd, STDERR_FILENO);
    execve(argv[0], argv.data(), envp.data());
    const char msg[] = "error: annulus sweep: cannot execute the annulus binary\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  const int forkErrno = errno;
  closeAll();
  if (pid < 0) p.error = std::string("fork: ") + std::strerror(forkErrno);
  return pid;
}

std::string etaText(double meanRun_s, std::size_t remaining, int jobs) {
  if (remaining == 0) return "0 s";
  if (!(meanRun_s >= 0)) return "--";
  const double parallel = static_cast<double>(std::min<std::size_t>(remaining, static_cast<std::size_t>(jobs)));
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", meanRun_s * static_cast<double>(remaining) / parallel);
  return b;
}

void runPoints(std::vector<Point>& points, const SweepFile& f, const Settings& set) {
  const auto t0 = Clock::now();
  std::vector<std::size_t> queue;
  std::size_t resumed = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Point& p = points[i];
    if (f.mode == SweepMode::Simulate) {
      const std::string why = unfinishedReason(p, set);
      if (why.empty() && collectResults(p, f.mode)) {
        p.status = "resumed";
        std::cerr << "sweep " << f.name << ": point " << p.index << " " << f.key << "=" << p.valueText
                  << " already done (" << (p.dir / "summary.json").string() << " is for scenario " << p.scenarioHash
                  << "): not rerun\n";
        ++resumed;
        continue;
      }
      p.status = "to run";
      p.error.clear();
      if (why != "no summary.json")
        std::cerr << "sweep " << f.name << ": point " << p.index << " reruns: " << why << "\n";
    }
    queue.push_back(i);
  }
  std::cerr << "sweep " << f.name << ": " << points.size() << " points of " << f.key << ", " << queue.size()
            << " to run (" << resumed << " done earlier), " << set.jobs << " at a time\n";
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0, done = resumed, ran = 0, failed = 0;
  double ranWall_s = 0.0;
  auto finish = [&](Point& p) {
    ++done;
    if (p.status == "failed") ++failed;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    std::fprintf(stderr, "sweep %s: [%zu/%zu done, %zu failed, elapsed %.1f s, ETA %s] point %zu %s=%s: %s, %.1f s%s%s\n",
                 f.name.c_str(), done, points.size(), failed, elapsed,
                 etaText(ran ? ranWall_s / static_cast<double>(ran) : std::nan(""), points.size() - done, set.jobs).c_str(),
                 p.index, f.key.c_str(), p.valueText.c_str(), p.status.c_str(), p.wall_s,
                 p.error.empty() ? "" : ": ", p.error.c_str());
  };
  while (next < queue.size() || !running.empty()) {
    while (next < queue.size() && running.size() < static_cast<std::size_t>(set.jobs)) {
      Point& p = points[queue[next++]];
      const pid_t pid = startChild(p, f.mode, set.jobs);
      if (pid < 0) {
        p.status = "failed";
        finish(p);
        continue;
      }
      running[pid] = {p.index - 1, Clock::now()};
      std::cerr << "sweep " << f.name << ": point " << p.index << " " << f.key << "=" << p.valueText
                << " started (" << (p.dir / "stderr.log").string() << ")\n";
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Point& p = points[it->second.first];
    p.wall_s = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    running.erase(it);
    ++ran;
    ranWall_s += p.wall_s;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      p.status = collectResults(p, f.mode) ? "ok" : "failed";
    } else {
      p.status = "failed";
      const std::string last = lastStderrLine(p.dir / "stderr.log");
      const std::string how = WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                                : "killed by signal " + std::to_string(WTERMSIG(status));
      p.error = last.empty() ? how : how + ": " + last;
    }
    finish(p);
  }
}

std::size_t countStatus(const std::vector<Point>& points, const std::string& status) {
  return static_cast<std::size_t>(
      std::count_if(points.begin(), points.end(), [&](const Point& p) { return p.status == status; }));
}

// The column names of the results, in order (a modal sweep's follow the modes it found).
std::vector<std::string> resultColumns(const std::vector<Point>& points, SweepMode mode) {
  std::vector<std::string> cols;
  if (mode == SweepMode::Simulate) {
    for (const Quantity& q : kSimulateQuantities) cols.emplace_back(q.column);
    return cols;
  }
  for (const Point& p : points)
    for (const auto& [name, v] : p.results)
      if (std::find(cols.begin(), cols.end(), name) == cols.end()) cols.push_back(name);
  return cols;
}

double resultOf(const Point& p, const std::string& column) {
  for (const auto& [name, v] : p.results)
    if (name == column) return v;
  return std::nan("");
}

std::string plotLabel(const std::string& column, SweepMode mode) {
  if (mode == SweepMode::Simulate)
    for (const Quantity& q : kSimulateQuantities)
      if (column == q.column) return q.label;
  return column;
}

void writeOutputs(const std::vector<Point>& points, const SweepFile& f, const Settings& set, double wall_s) {
  const fs::path out = *set.outDir;
  const std::vector<std::string> cols = resultColumns(points, f.mode);
  const std::string unit = rom::operatingPointFields()[static_cast<std::size_t>(rom::operatingPointFieldIndex(f.key))].unit;
  auto finite = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };

  ordered_json j;
  j["sweep"] = f.name;
  j["key"] = f.key;
  j["unit"] = unit;
  j["values"] = f.values;
  j["mode"] = f.mode == SweepMode::Simulate ? "simulate" : "modal";
  j["base"] = f.base.string();
  if (!f.study.empty()) j["study"] = f.study;
  if (f.mode == SweepMode::Simulate) {
    j["fidelity"] = set.fidelity;
    j["fluid_model"] = set.fluidModel;
  }
  j["jobs"] = set.jobs;
  j["wall_s"] = wall_s;
  ordered_json arr = ordered_json::array();
  for (const Point& p : points) {
    ordered_json e;
    e["point"] = p.index;
    e["value"] = p.value;
    e["dir"] = p.dir.filename().string();
    e["status"] = p.status;
    e["wall_s"] = finite(p.wall_s);
    if (!p.scenarioHash.empty()) e["scenario_hash"] = p.scenarioHash;
    if (!p.error.empty()) e["error"] = p.error;
    ordered_json r = ordered_json::object();
    for (const auto& [name, v] : p.results) r[name] = finite(v);
    e["results"] = r;
    if (!p.modeKinds.empty()) e["mode_kinds"] = p.modeKinds;
    arr.push_back(e);
  }
  j["points"] = arr;
  j["failed"] = countStatus(points, "failed");
  std::ofstream((out / "sweep.json").string()) << j.dump(2) << "\n";

  std::vector<std::string> header = {"point", f.key, "status_ok", "wall_s"};
  header.insert(header.end(), cols.begin(), cols.end());
  io::CsvWriter csv((out / "sweep.csv").string(), header);
  for (const Point& p : points) {
    std::vector<double> row = {static_cast<double>(p.index), p.value, p.status == "failed" ? 0.0 : 1.0, p.wall_s};
    for (const auto& c : cols) row.push_back(resultOf(p, c));
    csv.row(row);
  }

  // One plot per quantity over the points that have it, in the order of the swept value.
  std::vector<const Point*> byValue;
  for (const Point& p : points)
    if (p.status != "failed") byValue.push_back(&p);
  std::sort(byValue.begin(), byValue.end(), [](const Point* a, const Point* b) { return a->value < b->value; });
  const std::string series = f.mode == SweepMode::Modal
                                 ? std::string("annulus modal")
                                 : "annulus (" + set.fidelity + ", " + set.fluidModel + ")";
  for (const std::string& c : cols) {
    std::vector<double> xs, ys;
    for (const Point* p : byValue)
      if (const double v = resultOf(*p, c); std::isfinite(v)) {
        xs.push_back(p->value);
        ys.push_back(v);
      }
    if (xs.empty()) continue;
    io::SvgPlot plot(f.name + ": " + plotLabel(c, f.mode), f.key + " (" + unit + ")", plotLabel(c, f.mode));
    plot.addLine(series, xs, ys).addScatter("points", xs, ys);
    plot.save((out / (c + ".svg")).string());
  }
}

int listPoints(const std::vector<Point>& points, const SweepFile& f, const Settings& set) {
  std::cout << "sweep " << f.name << ": " << f.key << " at " << points.size() << " points, mode "
            << (f.mode == SweepMode::Simulate ? "simulate" : "modal") << ", base " << f.base.string() << "\n";
  if (!f.study.empty()) std::cout << "study: " << f.study << "\n";
  for (const Point& p : points) {
    std::string state = "to run";
    if (f.mode == SweepMode::Simulate && set.outDir && unfinishedReason(p, set).empty()) state = "done (resumable)";
    std::cout << "  " << p.dir.filename().string() << "  " << f.key << "=" << p.valueText << "  [" << state
              << "]  " << shellQuoted(p.argv) << "\n";
  }
  return kExitOk;
}

int run(const Args& args) {
  Settings set;
  set.sweepPath = args.positional(0, "SWEEP.yaml");
  if (args.positionals().size() > 1)
    throw InputError(args.positionals()[1], "unexpected argument; usage: annulus sweep SWEEP.yaml --out DIR ...");
  set.outDir = args.value("out");
  set.fidelity = args.value("fidelity").value_or(set.fidelity);
  set.fluidModel = args.value("fluid-model").value_or(set.fluidModel);
  set.jobs = parseJobs(args);
  parseFidelity(set.fidelity);
  parseFluidModel(set.fluidModel);
  ProblemList problems;
  const SweepFile f = loadSweepFile(set.sweepPath, problems);
  if (f.mode == SweepMode::Modal && (args.has("fidelity") || args.has("fluid-model")))
    problems.add(args.has("fidelity") ? "--fidelity" : "--fluid-model",
                 "applies to simulate sweeps; '" + set.sweepPath + "' is a modal sweep (mode: modal)");
  std::vector<Point> points;
  if (f.pointsCheckable && !f.values.empty()) points = planPoints(f, set, problems);
  if (!set.outDir && !args.has("list"))
    problems.add("--out", "required flag is missing (the sweep's folder; or --list to plan only)");
  problems.throwIfAny();
  if (args.has("list")) return listPoints(points, f, set);
  fs::create_directories(*set.outDir);
  const auto t0 = Clock::now();
  runPoints(points, f, set);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  writeOutputs(points, f, set, wall);
  const std::size_t failed = countStatus(points, "failed"), resumed = countStatus(points, "resumed");
  std::printf("wrote %s, sweep.csv and plots: %zu points (%zu run, %zu done earlier, %zu failed) in %.1f s\n",
              (fs::path(*set.outDir) / "sweep.json").string().c_str(), points.size(), points.size() - failed - resumed,
              resumed, failed, wall);
  return failed ? kExitFailure : kExitOk;
}

const Registrar reg({"sweep",
                     "annulus sweep SWEEP.yaml --out DIR [--jobs N] [--fidelity as_given|calibration|standard|fine] "
                     "[--fluid-model two-way|added-mass] [--list]",
                     "Runs one sweep file (models/scenarios/sweeps/: a base scenario, an operating-point key and "
                     "its values) as one `annulus simulate` (or `annulus modal`) child per point, --jobs at a "
                     "time; resumes points whose summary.json matches; writes sweep.json, sweep.csv and an SVG "
                     "per quantity against the swept value. --list prints the points and their commands only.",
                     {"out", "jobs", "fidelity", "fluid-model"},
                     {"list"},
                     run});

}  // namespace
}  // namespace annulus::cli
