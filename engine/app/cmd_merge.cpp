// quadmc merge A.h5 B.h5 ... -o ALL.h5: reassemble the shards of one study.
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "quadmc/io/durable.hpp"
#include "quadmc/io/results.hpp"

namespace quadmc::app {

void add_merge_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> inputs;
    std::string output;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("merge", "Merge shard results of one study into one file");
  cmd->footer(R"(Examples:
  quadmc run STUDY.json -o s0.h5 --shard 0/2     # machine 1
  quadmc run STUDY.json -o s1.h5 --shard 1/2     # machine 2
  quadmc merge s0.h5 s1.h5 -o all.h5

The inputs must be complete (no .partial: finish a shard with --resume first) and undamaged, come
from the same study (study_sha256) and engine build, with no run in two inputs and every run in
one; the datasets of the result equal those of a single-machine run.)");
  cmd->add_option("inputs", a->inputs, "Shard results files")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "Merged results file")->required();
  cmd->add_flag("--force", a->force, "Replace an existing output");
  cmd->callback([a] {
    if (a->output.empty()) throw std::runtime_error("-o is empty: give the merged file to write");
    const io::OutputLock lock(a->output);
    if (std::filesystem::exists(a->output) && !a->force)
      throw std::runtime_error(a->output + " exists: use --force to replace it");
    std::vector<std::filesystem::path> in(a->inputs.begin(), a->inputs.end());
    io::merge_results(in, a->output);
    std::cerr << "merged " << in.size() << " files into " << a->output << "\n";
  });
}

}  // namespace quadmc::app
