#pragma once
// A kept trajectory: named signals of one flight, sampled on (a decimation of) the integrator
// grid, stored as /trajectories/sample_<K>/<variant>/<signal> (schemas/results.md).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "quadmc/config/params.hpp"
#include "quadmc/io/h5.hpp"

namespace quadmc::io {

struct Signal {
  std::string name;          // e.g. "position"
  std::string units;         // SI, e.g. "m"
  std::size_t width = 1;     // 1, 3 or 4 columns
  std::vector<double> data;  // row-major, rows = data.size() / width
  std::size_t rows() const { return width ? data.size() / width : 0; }
};

struct Trajectory {
  std::string variant;
  Factors factors;
  std::vector<Signal> signals;
  const Signal* find(const std::string& name) const;
};

std::string sample_group_name(std::uint64_t sample);  // "sample_<K>"

// Names of a signal's columns: roll, pitch, yaw for "euler"; x, y, z for other 3-column signals;
// 1..4 (rotors) for 4 columns; empty for a single column. Stored as the `columns` attribute of
// each trajectory dataset and used for the CSV header ("euler_roll[rad]").
std::vector<std::string> column_names(const Signal& s);

// Writes `parent/sample_<K>/<variant>/<signal>` for each trajectory; each variant group carries
// its factor values as 0/1 attributes named after the toggles.
void write_trajectories(hid_t parent, std::uint64_t sample, std::span<const Trajectory> trajs,
                        const h5::Storage& storage);

// Reads back every variant of `parent/sample_<K>`.
std::vector<Trajectory> read_trajectories(hid_t parent, std::uint64_t sample);

// One row per step, columns "t[s],position_x[m],...,euler_roll[rad],...": a plain CSV.
void write_csv(const std::filesystem::path& file, const Trajectory& traj);

}  // namespace quadmc::io
