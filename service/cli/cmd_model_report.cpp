// `annulus model-report MODEL.json --out DIR`: the accuracy report of a model artifact (CV tables,
// leave-one-out predicted-vs-computed SVG plots, CSV), recomputed from the artifact.
#include <iostream>

#include "annulus/rom/model.hpp"
#include "annulus/rom/report.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

int run(const Args& args) {
  const auto model = rom::Model::loadFile(args.positional(0, "MODEL.json"));
  const std::string out = args.require("out");
  rom::writeAccuracyReport(*model, out);
  std::cout << "wrote " << out << "/report.md and " << model->data().outputs.size()
            << " parity plots (leave-one-out, " << model->data().trainingInputs.size() << " runs)";
  if (const auto& f = model->data().fine)
    std::cout << " and " << f->outputs.size() << " " << f->coarseName << "-vs-" << f->name
              << " plots (" << f->inputs.size() << " " << f->name << " runs)";
  std::cout << "\n";
  return kExitOk;
}

const Registrar reg(
    {"model-report",
     "annulus model-report MODEL.json --out DIR",
     "Accuracy report of a model artifact: report.md with the cross-validation table, "
     "leave-one-out predicted-vs-computed plots (SVG) with 95% intervals, CSV per "
     "output; for a two-level model also the fine level's LOO beside the coarse "
     "level on the fine runs, with coarse-vs-fine plots.",
     {"out"},
     {},
     run});

}  // namespace
}  // namespace annulus::cli
