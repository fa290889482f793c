#include "server/wits0_config.hpp"

#include <yaml-cpp/yaml.h>

namespace annulus::server {

Wits0Config parseWits0Config(const YAML::Node& n, ProblemList& problems) {
  Wits0Config c;
  c.enabled = true;
  if (!n.IsMap()) {
    problems.add("wits0", "must be a mapping (docs/interfaces.md \"WITS0 adapter\")");
    return c;
  }
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    const std::string path = "wits0." + key;
    try {
      if (key == "mode") {
        c.mode = kv.second.as<std::string>();
        if (c.mode != "client" && c.mode != "listen")
          problems.add(path, "'" + c.mode + "' is not one of client | listen");
      } else if (key == "address") {
        c.address = kv.second.as<std::string>();
      } else if (key == "map") {
        c.map = kv.second.as<std::string>();
      } else if (key == "units") {
        const std::string u = kv.second.as<std::string>();
        if (u == "metric")
          c.units = telemetry::Wits0Units::Metric;
        else if (u == "us")
          c.units = telemetry::Wits0Units::Us;
        else
          problems.add(path, "'" + u + "' is not one of metric | us");
      } else if (key == "send_after_receive") {
        c.sendAfterReceive = kv.second.as<bool>();
      } else if (key == "advice") {
        c.advice.clear();
        const int record = kv.second["record"] ? kv.second["record"].as<int>() : 1;
        for (const auto& it : kv.second["items"]) {
          const std::string code = it.first.as<std::string>(), name = it.second.as<std::string>();
          const auto field = telemetry::adviceFieldNamed(name);
          if (code.size() != 4 || !field) {
            problems.add(path + ".items." + code,
                         "needs RRII: predicted_torque | predicted_torque_sigma | "
                         "friction_estimate | resonance_risk_level | recommended_rpm");
            continue;
          }
          const int rr = std::stoi(code.substr(0, 2));
          if (rr != record)
            problems.add(path + ".items." + code, "is not in record " + std::to_string(record));
          c.advice[std::stoi(code)] = *field;
        }
      } else {
        problems.add(path,
                     "unknown key; allowed: mode, address, map, units, send_after_receive, advice");
      }
    } catch (const std::exception& e) {
      problems.add(path, std::string("malformed: ") + e.what());
    }
  }
  return c;
}

}  // namespace annulus::server
