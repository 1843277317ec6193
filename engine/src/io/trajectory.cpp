#include "quadmc/io/trajectory.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace quadmc::io {

const Signal* Trajectory::find(const std::string& name) const {
  for (const auto& s : signals)
    if (s.name == name) return &s;
  return nullptr;
}

std::string sample_group_name(std::uint64_t sample) {
  return "sample_" + std::to_string(sample);
}

std::vector<std::string> column_names(const Signal& s) {
  if (s.width == 3 && s.name == "euler") return {"roll", "pitch", "yaw"};
  if (s.width == 3) return {"x", "y", "z"};
  std::vector<std::string> out;
  if (s.width > 1)
    for (std::size_t c = 0; c < s.width; ++c) out.push_back(std::to_string(c + 1));
  return out;
}

void write_trajectories(hid_t parent, std::uint64_t sample, std::span<const Trajectory> trajs,
                        const h5::Storage& storage) {
  h5::Handle g = h5::create_group(parent, sample_group_name(sample));
  for (const auto& tr : trajs) {
    h5::Handle vg = h5::create_group(g, tr.variant);
    const bool flags[] = {tr.factors.gyro, tr.factors.centripetal, tr.factors.drag, tr.factors.wind,
                          tr.factors.rotor_inertia};
    for (std::size_t i = 0; i < kFactorNames.size(); ++i)
      h5::set_attr(vg, kFactorNames[i], static_cast<std::int64_t>(flags[i]));
    for (const auto& s : tr.signals) {
      h5::write_vector<double>(vg, s.name, s.data, storage, s.width);
      h5::Handle d = h5::open_dataset(vg, s.name);
      h5::set_attr(d, "units", s.units);
      if (s.width > 1) h5::set_attr(d, "columns", column_names(s));
    }
  }
}

std::vector<Trajectory> read_trajectories(hid_t parent, std::uint64_t sample) {
  h5::Handle g = h5::open_group(parent, sample_group_name(sample));
  std::vector<Trajectory> out;
  for (const auto& vname : h5::child_names(g)) {
    h5::Handle vg = h5::open_group(g, vname);
    Trajectory tr;
    tr.variant = vname;
    bool* flags[] = {&tr.factors.gyro, &tr.factors.centripetal, &tr.factors.drag, &tr.factors.wind,
                     &tr.factors.rotor_inertia};
    for (std::size_t i = 0; i < kFactorNames.size(); ++i)
      *flags[i] = h5::attr_int(vg, kFactorNames[i]) != 0;
    for (const auto& sname : h5::child_names(vg)) {
      Signal s;
      s.name = sname;
      h5::Handle d = h5::open_dataset(vg, sname);
      const auto sh = h5::shape(d);
      s.width = sh.size() == 2 ? sh[1] : 1;
      s.units = h5::attr_string(d, "units");
      s.data = h5::read_vector<double>(vg, sname);
      tr.signals.push_back(std::move(s));
    }
    out.push_back(std::move(tr));
  }
  return out;
}

void write_csv(const std::filesystem::path& file, const Trajectory& traj) {
  std::ofstream os(file);
  if (!os) throw std::runtime_error("cannot write " + file.string());
  std::size_t rows = 0;
  bool first = true;
  for (const auto& s : traj.signals) {
    rows = std::max(rows, s.rows());
    const auto cols = column_names(s);
    for (std::size_t c = 0; c < s.width; ++c) {
      os << (first ? "" : ",") << s.name;
      if (c < cols.size()) os << "_" << cols[c];
      os << "[" << s.units << "]";
      first = false;
    }
  }
  os << "\n";
  char buf[32];
  for (std::size_t r = 0; r < rows; ++r) {
    first = true;
    for (const auto& s : traj.signals)
      for (std::size_t c = 0; c < s.width; ++c) {
        // %.17g round-trips every double exactly; a shorter signal leaves its cells empty.
        buf[0] = '\0';
        if (r < s.rows()) std::snprintf(buf, sizeof buf, "%.17g", s.data[r * s.width + c]);
        os << (first ? "" : ",") << buf;
        first = false;
      }
    os << "\n";
  }
}

}  // namespace quadmc::io
