// The small study shape the io tests write and read: 5 samples x 3 variants, one parameter, two
// metrics, sample 2's trajectory kept, sample 3's last run failed.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include "quadmc/io/results.hpp"

namespace quadmc::io::fixture {

// A fresh path under the build tree's scratch directory (the file, and a partial's side
// directory, removed).
inline std::filesystem::path scratch(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "io";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove_all(p);
  fs::remove_all(p.string() + ".d");
  return p;
}

inline Results skeleton() {
  Results r;
  r.engine_version = "test";
  r.git_commit = "abc";
  r.created_utc = "2026-01-01T00:00:00Z";
  r.study_name = "unit";
  r.study_json = R"({"name":"unit"})";
  r.study_sha256 = "0123";
  r.seed = 0xfedcba9876543210ull;  // above 2^63: must survive as uint64
  r.sample_count = 5;
  r.variants = {{"simplified", {}}, {"gyro", {true}}, {"full", {true, true, true, true, false}}};
  r.reference_variant = 0;
  r.status_names = {"ok", "diverged", "tilt_exceeded", "crashed", "timeout", "error"};
  r.trajectory_samples = {2};
  r.metric_specs = {{"m_a", "m", "first"}, {"m_b", "s", "second"}};
  ParamColumn p{"vehicle.mass", "/vehicle/mass", "uniform(0.9, 1.1)", {}};
  for (std::uint64_t k = 0; k < 15; ++k)
    p.values.push_back(0.9 + 0.01 * static_cast<double>(k / 3));
  r.params.push_back(p);
  allocate_rows(r);
  return r;
}

inline SampleRows rows_for(std::uint64_t sample) {
  SampleRows s;
  s.sample = sample;
  for (int v = 0; v < 3; ++v) {
    RunRow r;
    r.status = (sample == 3 && v == 2) ? 1 : 0;
    r.wall_time_s = 0.001 * static_cast<double>(sample);
    r.message = r.status ? "diverged at t = 1.5 s" : "";
    r.metrics = {static_cast<double>(sample) + 0.1 * v, std::sqrt(2.0) * static_cast<double>(v)};
    s.runs.push_back(r);
  }
  if (sample == 2) {
    Trajectory t{
        "gyro",
        {true},
        {{"t", "s", 1, {0.0, 0.5, 1.0}}, {"position", "m", 3, {0, 0, 0, 0, 0.1, 0, 0, 0.2, 0}}}};
    s.trajectories.push_back(t);
  }
  return s;
}

}  // namespace quadmc::io::fixture
