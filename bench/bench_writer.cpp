// quadmc_bench_writer: the writer's ceiling -- how many rows (runs) per second the partial file
// takes from the runner's sink (io::PartialFile::write, the one writer of a run, and under MPI the
// coordinator's only serial work besides unpacking, also timed), with kept trajectories off or on
// for every sample. The rows are one real sample of the study flown once and copied to every sample
// index, so flying costs nothing here. Not a test: numbers go to docs/cluster.md.
//
//   quadmc_bench_writer STUDY.json [--samples N] [--batch B] [--dir DIR]
//                       [--trajectories | --workers-write-trajectories]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadmc/io/results.hpp"
#include "quadmc/runner/study_runner.hpp"
#ifdef QUADMC_WITH_MPI
#include "quadmc/mpi/wire.hpp"
#endif

using namespace quadmc;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

// CPU time of this thread: what the writer costs, apart from other load on a shared machine.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s STUDY.json [--samples N] [--batch B] [--trajectories] [--dir D]\n",
                 argv[0]);
    return 2;
  }
  std::uint64_t samples = 4096, batch = 64;
  bool trajectories = false;
  bool workers_write = false;  // MPI: worker ranks write the side files, rank 0 only the rows
  fs::path dir = fs::temp_directory_path() / "quadmc-bench-writer";
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--samples" && i + 1 < argc)
      samples = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--batch" && i + 1 < argc)
      batch = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--trajectories")
      trajectories = true;
    else if (a == "--workers-write-trajectories")
      trajectories = workers_write = true;
    else if (a == "--dir" && i + 1 < argc)
      dir = argv[++i];
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  nlohmann::json j;
  std::ifstream(argv[1]) >> j;
  j["sampling"]["samples"] = samples;
  if (j["sampling"].value("design", "") == "saltelli") j["sampling"]["design"] = "random";
  j["outputs"]["trajectory_samples"] = nlohmann::json::array();
  if (trajectories)
    for (std::uint64_t k = 0; k < samples; ++k) j["outputs"]["trajectory_samples"].push_back(k);
  else
    j["outputs"]["trajectory_samples"].push_back(0);
  study::ParseOptions po;
  po.allow_large = true;
  const study::Study s = study::parse_study(j, po);
  const std::uint64_t V = s.variants.size();

  const auto t_fly = Clock::now();
  const auto fly = runner::sample_function(s, nullptr);
  io::SampleRows one = *fly(0);
  std::vector<io::Trajectory> one_trajectories = std::move(one.trajectories);
  one.trajectories.clear();
  const double fly_s = std::chrono::duration<double>(Clock::now() - t_fly).count();

  fs::create_directories(dir);
  const fs::path partial = dir / "bench.h5.partial";
  fs::remove(partial);
  const auto skeleton = runner::make_skeleton(s, runner::Shard{});
  const auto t_create = Clock::now();
  auto file = io::PartialFile::create(partial, skeleton);
  const double create_s = std::chrono::duration<double>(Clock::now() - t_create).count();

  double side_s = 0;
  double write_s = 0, wire_s = 0, write_cpu_s = 0, wire_cpu_s = 0;
  std::uint64_t wire_bytes = 0;
  for (std::uint64_t k0 = 0; k0 < samples; k0 += batch) {
    std::vector<io::SampleRows> rows;
    for (std::uint64_t k = k0; k < std::min(samples, k0 + batch); ++k) {
      rows.push_back(one);
      rows.back().sample = k;
      if (trajectories) rows.back().trajectories = one_trajectories;
      // The checksum is the flying thread's (runner::sample_function), computed once per sample
      // wherever it is flown: here, off the writer's clock, as for the rank that flew it.
      rows.back().checksum = io::sample_checksum(rows.back());
    }
    double side_wall_s = 0;
    if (workers_write) {  // what the workers do in parallel, off rank 0's clock
      const auto t = Clock::now();
      for (auto& r : rows) {
        io::PartialFile::write_side_file(partial, r.sample, r.trajectories);
        r.trajectories.clear();
      }
      side_wall_s = std::chrono::duration<double>(Clock::now() - t).count();
    }
    side_s += side_wall_s;
#ifdef QUADMC_WITH_MPI
    const auto bytes = mpi::pack(rows);  // on the worker that flew them: off rank 0's clock
    wire_bytes += bytes.size();
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    rows = mpi::unpack(bytes);
    wire_s += std::chrono::duration<double>(Clock::now() - t0).count();
    wire_cpu_s += cpu_seconds() - c0;
#endif
    const auto t1 = Clock::now();
    const double c1 = cpu_seconds();
    if (workers_write)  // rank 0's check that a worker's side file is there
      for (const auto& r : rows)
        if (!fs::exists(io::PartialFile::side_file(partial, r.sample))) return 1;
    file.write(rows);
    write_s += std::chrono::duration<double>(Clock::now() - t1).count();
    write_cpu_s += cpu_seconds() - c1;
  }
  const auto t_fin = Clock::now();
  file.finalize(dir / "bench.h5");
  const double finalize_s = std::chrono::duration<double>(Clock::now() - t_fin).count();
  const double rows = static_cast<double>(samples * V);
  std::printf("study %s: %llu samples x %llu variants, %zu metrics, trajectories %s, batch %llu\n",
              s.name.c_str(), static_cast<unsigned long long>(samples),
              static_cast<unsigned long long>(V), skeleton.metric_specs.size(),
              workers_write  ? "every sample, written by the workers"
              : trajectories ? "every sample"
                             : "off",
              static_cast<unsigned long long>(batch));
  std::printf("flying one sample: %.3f s (%.1f runs/s on 1 core)\n", fly_s, V / fly_s);
  std::printf("create partial: %.3f s\n", create_s);
  std::printf("write: %.3f s = %.0f rows/s (%.0f samples/s); per CPU second %.0f rows/s\n", write_s,
              rows / write_s, samples / write_s, rows / write_cpu_s);
  if (wire_s > 0)
    std::printf("unpack: %.3f s = %.0f rows/s, %.1f kB per sample; per CPU second %.0f\n", wire_s,
                rows / wire_s, wire_bytes / 1e3 / samples, rows / wire_cpu_s);
  std::printf("writer total (write + unpack): %.0f rows/s; per CPU second %.0f rows/s\n",
              rows / (write_s + wire_s), rows / (write_cpu_s + wire_cpu_s));
  if (workers_write)
    std::printf("side files (the workers' share, 1 rank): %.3f s = %.0f rows/s\n", side_s,
                rows / side_s);
  std::printf("finalize: %.3f s (%.0f rows/s)\n", finalize_s, rows / finalize_s);
  fs::remove_all(dir);
  return 0;
}
