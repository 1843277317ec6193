// Writing the results file: every root attribute and dataset (layout.hpp), and the durable
// temporary-then-rename protocol of final files.
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

#include "layout.hpp"
#include "quadmc/io/durable.hpp"

namespace quadmc::io {
namespace fs = std::filesystem;
namespace layout {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class T>
void write_column(hid_t g, const std::string& name, const std::vector<T>& v, const h5::Storage& st,
                  T fill) {
  h5::write_vector<T>(g, name, std::span<const T>(v), st, 1, &fill);
}

}  // namespace

bool factor_value(const Factors& f, std::size_t i) {
  const bool v[] = {f.gyro, f.centripetal, f.drag, f.wind, f.rotor_inertia};
  return v[i];
}
void set_factor(Factors& f, std::size_t i, bool value) {
  bool* v[] = {&f.gyro, &f.centripetal, &f.drag, &f.wind, &f.rotor_inertia};
  *v[i] = value;
}

std::size_t variant_name_length(const std::vector<VariantInfo>& variants) {
  std::size_t n = kMinVariantNameLength;
  for (const auto& v : variants) n = std::max(n, v.name.size() + 1);
  return n;
}

h5::Handle variant_type(std::size_t len) {
  const std::size_t nf = kFactorNames.size();
  h5::Handle t(H5Tcreate(H5T_COMPOUND, len + nf + 1), H5Tclose, "variant type");
  h5::Handle s = h5::string_type(len);
  h5::check(H5Tinsert(t, "name", 0, s), "variant name");
  for (std::size_t i = 0; i < nf; ++i)
    h5::check(H5Tinsert(t, kFactorNames[i], len + i, H5T_NATIVE_UINT8), "variant flag");
  h5::check(H5Tinsert(t, "reference", len + nf, H5T_NATIVE_UINT8), "variant reference");
  return t;
}

std::vector<char> variant_records(const Results& r, std::size_t len) {
  const std::size_t nf = kFactorNames.size(), size = len + nf + 1;
  std::vector<char> buf(r.variants.size() * size, '\0');
  for (std::size_t v = 0; v < r.variants.size(); ++v) {
    char* rec = buf.data() + v * size;
    std::memcpy(rec, r.variants[v].name.data(), r.variants[v].name.size());
    for (std::size_t i = 0; i < nf; ++i)
      rec[len + i] = static_cast<char>(factor_value(r.variants[v].factors, i));
    rec[len + nf] = static_cast<char>(v == r.reference_variant);
  }
  return buf;
}

void write_everything(hid_t f, const Results& r, const h5::Storage& st) {
  h5::set_attr(f, "format", kFormatName);
  h5::set_attr(f, "format_version", r.format_version);
  h5::set_attr(f, "numerics_version", r.numerics_version);
  h5::set_attr(f, "engine_version", r.engine_version);
  h5::set_attr(f, "git_commit", r.git_commit);
  h5::set_attr(f, "created_utc", r.created_utc);
  h5::set_attr(f, "study_name", r.study_name);
  h5::set_attr(f, "study_json", r.study_json);
  h5::set_attr(f, "study_sha256", r.study_sha256);
  if (!r.study_warnings.empty()) h5::set_attr(f, "study_warnings", r.study_warnings);
  h5::set_attr_u64(f, "seed", r.seed);
  h5::set_attr(f, "shard", r.shard);
  h5::set_attr(f, "complete", static_cast<std::int64_t>(r.complete));
  h5::set_attr_u64(f, "sample_count", r.sample_count);
  h5::set_attr_u64(f, "variant_count", r.variants.size());
  h5::set_attr_u64s(f, "trajectory_samples", r.trajectory_samples);

  h5::Handle runs = h5::create_group(f, "runs");
  h5::set_attr(runs, "reference_variant", r.variants.at(r.reference_variant).name);
  h5::set_attr(runs, "row_order", "run_id = sample_id * variant_count + variant_id");
  write_column<std::uint64_t>(runs, "run_id", r.run_id, st, 0);
  write_column<std::uint64_t>(runs, "sample_id", r.sample_id, st, 0);
  write_column<std::uint32_t>(runs, "variant_id", r.variant_id, st, 0);
  {
    std::vector<std::string> names;
    for (const auto& v : r.variants) names.push_back(v.name);
    h5::Handle d = h5::open_dataset(runs, "variant_id");
    h5::set_attr(d, "names", names);
  }
  write_column<std::int32_t>(runs, "status", r.status, st, kStatusNotRun);
  {
    h5::Handle d = h5::open_dataset(runs, "status");
    h5::set_attr(d, "names", r.status_names);
    h5::set_attr(d, "not_run", static_cast<std::int64_t>(kStatusNotRun));
  }
  write_column<double>(runs, "wall_time_s", r.wall_time_s, st, kNaN);
  {
    h5::Handle d = h5::open_dataset(runs, "wall_time_s");
    h5::set_attr(d, "units", "s");
  }
  h5::write_strings(runs, "message", r.message, kMessageLength, st);
  write_column<std::uint8_t>(runs, "done", r.done, st, 0);
  {
    std::vector<std::uint64_t> sums = r.checksum;
    sums.resize(r.sample_count, 0);
    write_column<std::uint64_t>(runs, "checksum", sums, st, 0);
    h5::Handle d = h5::open_dataset(runs, "checksum");
    h5::set_attr(d, "per", "sample");
  }
  {
    const std::size_t len = variant_name_length(r.variants);
    const auto recs = variant_records(r, len);
    h5::Handle t = variant_type(len);
    h5::Handle d =
        h5::create_dataset(runs, "variants", t, r.variants.size(), 1, h5::Storage{true, 0});
    h5::write_rows(d, t, 0, r.variants.size(), 1, recs.data());
  }

  h5::Handle factors = h5::create_group(f, "factors");
  for (std::size_t i = 0; i < kFactorNames.size(); ++i) {
    std::vector<std::uint8_t> col(r.run_count());
    for (std::size_t k = 0; k < col.size(); ++k)
      col[k] = factor_value(r.variants.at(r.variant_id[k]).factors, i);
    write_column<std::uint8_t>(factors, kFactorNames[i], col, st, 0);
  }

  h5::Handle params = h5::create_group(f, "params");
  std::vector<std::string> pnames;
  for (const auto& p : r.params) {
    pnames.push_back(p.name);
    write_column<double>(params, p.name, p.values, st, kNaN);
    h5::Handle d = h5::open_dataset(params, p.name);
    h5::set_attr(d, "pointer", p.pointer);
    h5::set_attr(d, "describe", p.describe);
  }
  h5::set_attr(params, "names", pnames);
  if (!r.design_columns.empty()) {
    h5::Handle design = h5::create_group(f, "design");
    h5::set_attr(design, "columns", r.design_columns);
    h5::write_vector<double>(design, "unit_point", std::span<const double>(r.design_points), st,
                             r.design_columns.size(), &kNaN);
  }

  h5::Handle metrics = h5::create_group(f, "metrics");
  std::vector<std::string> mnames;
  for (std::size_t m = 0; m < r.metric_specs.size(); ++m) {
    const auto& spec = r.metric_specs[m];
    mnames.push_back(spec.name);
    write_column<double>(metrics, spec.name, r.metrics.at(m), st, kNaN);
    h5::Handle d = h5::open_dataset(metrics, spec.name);
    h5::set_attr(d, "units", spec.units);
    h5::set_attr(d, "definition", spec.definition);
  }
  h5::set_attr(metrics, "names", mnames);
}

std::string now_utc() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool bits_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace layout

namespace {

void copy_trajectories(hid_t dst_parent, const TrajectorySource& src) {
  h5::Handle f = h5::open_file(src.file, false);
  if (src.group != "/" && !h5::exists(f, src.group)) return;
  h5::Handle g = h5::open_group(f, src.group);
  for (const auto& name : h5::child_names(g)) {
    if (!src.only.empty() && name != src.only) continue;
    if (h5::exists(dst_parent, name))
      throw std::runtime_error("trajectories " + name + " appear twice (from " + src.file.string() +
                               ")");
    h5::check(H5Ocopy(g, name.c_str(), dst_parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
              "copy trajectories " + name + " from " + src.file.string());
  }
  g.close("group " + src.group + " of " + src.file.string());
  f.close(src.file.string());
}

}  // namespace

void write_results(const fs::path& p, const Results& r, std::span<const TrajectorySource> sources) {
  h5::Handle f = h5::create_file(p);
  layout::write_everything(f, r, h5::Storage{false, 4});
  {
    h5::Handle traj = h5::create_group(f, "trajectories");
    for (const auto& s : sources) copy_trajectories(traj, s);
    traj.close("group /trajectories of " + p.string());
  }
  f.close(p.string());
}

void write_results_durably(const fs::path& out, const Results& r,
                           std::span<const TrajectorySource> sources) {
  const fs::path tmp = out.string() + ".tmp";
  durable_remove(tmp);  // a previous attempt's leftover (the caller holds the output's lock)
  try {
    write_results(tmp, r, sources);
    // Read back what reached the disk: a file is presented as complete only if it is.
    const auto back = read_results(tmp);
    const auto d = differences(r, back);
    if (!d.empty())
      throw std::runtime_error("the file written to " + tmp.string() +
                               " does not read back as written (" + d.front() + ")");
    {
      h5::Handle f = h5::open_file(tmp, false);
      h5::Handle g = h5::open_group(f, "trajectories");
      for (const auto& name : h5::child_names(g))  // every chunk's Fletcher32 checked
        (void)read_trajectories(g.get(), std::stoull(name.substr(7)));
    }
    durable_rename(tmp, out);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace quadmc::io
