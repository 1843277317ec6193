#include "quadmc/io/results.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>

namespace quadmc::io {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kVariantNameLength = 64;

bool factor_value(const Factors& f, std::size_t i) {
  const bool v[] = {f.gyro, f.centripetal, f.drag, f.wind, f.rotor_inertia};
  return v[i];
}
void set_factor(Factors& f, std::size_t i, bool value) {
  bool* v[] = {&f.gyro, &f.centripetal, &f.drag, &f.wind, &f.rotor_inertia};
  *v[i] = value;
}

// /runs/variants: one compound row per variant (name, one uint8 per toggle, reference flag).
struct VariantRecord {
  char name[kVariantNameLength];
  std::uint8_t flags[kFactorNames.size()];
  std::uint8_t reference;
};

h5::Handle variant_type() {
  h5::Handle t(H5Tcreate(H5T_COMPOUND, sizeof(VariantRecord)), H5Tclose, "variant type");
  h5::Handle s = h5::string_type(kVariantNameLength);
  h5::check(H5Tinsert(t, "name", HOFFSET(VariantRecord, name), s), "variant name");
  for (std::size_t i = 0; i < kFactorNames.size(); ++i)
    h5::check(H5Tinsert(t, kFactorNames[i], HOFFSET(VariantRecord, flags) + i, H5T_NATIVE_UINT8),
              "variant flag");
  h5::check(H5Tinsert(t, "reference", HOFFSET(VariantRecord, reference), H5T_NATIVE_UINT8),
            "variant reference");
  return t;
}

template <class T>
void write_column(hid_t g, const std::string& name, const std::vector<T>& v, const h5::Storage& st,
                  T fill) {
  h5::write_vector<T>(g, name, std::span<const T>(v), st, 1, &fill);
}

void write_everything(hid_t f, const Results& r, const h5::Storage& st) {
  h5::set_attr(f, "format", kFormatName);
  h5::set_attr(f, "format_version", r.format_version);
  h5::set_attr(f, "engine_version", r.engine_version);
  h5::set_attr(f, "git_commit", r.git_commit);
  h5::set_attr(f, "created_utc", r.created_utc);
  h5::set_attr(f, "study_name", r.study_name);
  h5::set_attr(f, "study_json", r.study_json);
  h5::set_attr(f, "study_sha256", r.study_sha256);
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

  std::vector<VariantRecord> recs(r.variants.size());
  for (std::size_t v = 0; v < r.variants.size(); ++v) {
    std::memset(&recs[v], 0, sizeof(VariantRecord));
    std::memcpy(recs[v].name, r.variants[v].name.data(),
                std::min(kVariantNameLength, r.variants[v].name.size()));
    for (std::size_t i = 0; i < kFactorNames.size(); ++i)
      recs[v].flags[i] = factor_value(r.variants[v].factors, i);
    recs[v].reference = v == r.reference_variant;
  }
  {
    h5::Handle t = variant_type();
    h5::Handle d = h5::create_dataset(runs, "variants", t, recs.size(), 1, h5::Storage{true, 0});
    h5::write_rows(d, t, 0, recs.size(), 1, recs.data());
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
              "copy trajectories " + name);
  }
}

}  // namespace

std::size_t Results::metric_index(const std::string& name) const {
  for (std::size_t m = 0; m < metric_specs.size(); ++m)
    if (metric_specs[m].name == name) return m;
  throw std::out_of_range("no metric named " + name);
}

bool Results::sample_done(std::uint64_t sample) const {
  const std::size_t V = variants.size();
  for (std::size_t v = 0; v < V; ++v)
    if (!done.at(sample * V + v)) return false;
  return true;
}

void allocate_rows(Results& r) {
  const std::uint64_t V = r.variants.size();
  const std::uint64_t n = r.sample_count * V;
  r.run_id.resize(n);
  r.sample_id.resize(n);
  r.variant_id.resize(n);
  for (std::uint64_t k = 0; k < n; ++k) {
    r.run_id[k] = k;
    r.sample_id[k] = k / V;
    r.variant_id[k] = static_cast<std::uint32_t>(k % V);
  }
  r.status.assign(n, kStatusNotRun);
  r.wall_time_s.assign(n, kNaN);
  r.message.assign(n, "");
  r.done.assign(n, 0);
  r.metrics.assign(r.metric_specs.size(), std::vector<double>(n, kNaN));
  for (auto& p : r.params)
    if (p.values.size() != n) throw std::invalid_argument("parameter column " + p.name + " size");
}

void write_results(const fs::path& p, const Results& r, std::span<const TrajectorySource> sources) {
  h5::Handle f = h5::create_file(p);
  write_everything(f, r, h5::Storage{false, 4});
  h5::Handle traj = h5::create_group(f, "trajectories");
  for (const auto& s : sources) copy_trajectories(traj, s);
}

Results read_results(const fs::path& p) {
  h5::Handle f = h5::open_file(p, false);
  if (!h5::has_attr(f, "format") || h5::attr_string(f, "format") != kFormatName)
    throw std::runtime_error(p.string() +
                             " is not a quadmc results file (no format = " + kFormatName + ")");
  Results r;
  r.format_version = h5::attr_int(f, "format_version");
  if (r.format_version != kFormatVersion)
    throw std::runtime_error(p.string() + " has format_version " +
                             std::to_string(r.format_version) + "; this engine reads version " +
                             std::to_string(kFormatVersion));
  r.engine_version = h5::attr_string(f, "engine_version");
  r.git_commit = h5::attr_string(f, "git_commit");
  r.created_utc = h5::attr_string(f, "created_utc");
  r.study_name = h5::attr_string(f, "study_name");
  r.study_json = h5::attr_string(f, "study_json");
  r.study_sha256 = h5::attr_string(f, "study_sha256");
  r.seed = h5::attr_u64(f, "seed");
  r.shard = h5::attr_string(f, "shard");
  r.complete = h5::attr_int(f, "complete") != 0;
  r.sample_count = h5::attr_u64(f, "sample_count");
  r.trajectory_samples = h5::attr_u64s(f, "trajectory_samples");

  h5::Handle runs = h5::open_group(f, "runs");
  r.run_id = h5::read_vector<std::uint64_t>(runs, "run_id");
  r.sample_id = h5::read_vector<std::uint64_t>(runs, "sample_id");
  r.variant_id = h5::read_vector<std::uint32_t>(runs, "variant_id");
  r.status = h5::read_vector<std::int32_t>(runs, "status");
  r.wall_time_s = h5::read_vector<double>(runs, "wall_time_s");
  r.message = h5::read_strings(runs, "message");
  r.done = h5::read_vector<std::uint8_t>(runs, "done");
  {
    h5::Handle d = h5::open_dataset(runs, "status");
    r.status_names = h5::attr_strings(d, "names");
  }
  {
    h5::Handle d = h5::open_dataset(runs, "variants");
    const auto n = h5::shape(d).at(0);
    std::vector<VariantRecord> recs(n);
    h5::Handle t = variant_type();
    h5::check(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, recs.data()), "read variants");
    for (std::size_t v = 0; v < n; ++v) {
      VariantInfo vi;
      vi.name.assign(recs[v].name, strnlen(recs[v].name, kVariantNameLength));
      for (std::size_t i = 0; i < kFactorNames.size(); ++i)
        set_factor(vi.factors, i, recs[v].flags[i] != 0);
      if (recs[v].reference) r.reference_variant = static_cast<std::uint32_t>(v);
      r.variants.push_back(vi);
    }
  }
  h5::Handle params = h5::open_group(f, "params");
  for (const auto& name : h5::attr_strings(params, "names")) {
    ParamColumn c;
    c.name = name;
    c.values = h5::read_vector<double>(params, name);
    h5::Handle d = h5::open_dataset(params, name);
    c.pointer = h5::attr_string(d, "pointer");
    c.describe = h5::attr_string(d, "describe");
    r.params.push_back(std::move(c));
  }
  h5::Handle metrics = h5::open_group(f, "metrics");
  for (const auto& name : h5::attr_strings(metrics, "names")) {
    h5::Handle d = h5::open_dataset(metrics, name);
    r.metric_specs.push_back({name, h5::attr_string(d, "units"), h5::attr_string(d, "definition")});
    r.metrics.push_back(h5::read_vector<double>(metrics, name));
  }
  return r;
}

std::vector<Trajectory> read_trajectories(const fs::path& p, std::uint64_t sample) {
  h5::Handle f = h5::open_file(p, false);
  h5::Handle g = h5::open_group(f, "trajectories");
  return read_trajectories(g.get(), sample);
}

std::vector<std::string> differences(const Results& a, const Results& b) {
  std::vector<std::string> d;
  auto cmp = [&](bool same, const char* what) {
    if (!same) d.push_back(what);
  };
  cmp(a.format_version == b.format_version, "format_version");
  cmp(a.engine_version == b.engine_version, "engine_version");
  cmp(a.git_commit == b.git_commit, "git_commit");
  cmp(a.study_name == b.study_name, "study_name");
  cmp(a.study_json == b.study_json, "study_json");
  cmp(a.study_sha256 == b.study_sha256, "study_sha256");
  cmp(a.seed == b.seed, "seed");
  cmp(a.sample_count == b.sample_count, "sample_count");
  bool same_variants = a.variants.size() == b.variants.size();
  for (std::size_t v = 0; same_variants && v < a.variants.size(); ++v)
    same_variants =
        a.variants[v].name == b.variants[v].name && a.variants[v].factors == b.variants[v].factors;
  cmp(same_variants && a.reference_variant == b.reference_variant, "runs/variants");
  cmp(a.status_names == b.status_names, "runs/status names");
  cmp(a.trajectory_samples == b.trajectory_samples, "trajectory_samples");
  cmp(a.run_id == b.run_id, "runs/run_id");
  cmp(a.sample_id == b.sample_id, "runs/sample_id");
  cmp(a.variant_id == b.variant_id, "runs/variant_id");
  cmp(a.status == b.status, "runs/status");
  cmp(a.message == b.message, "runs/message");
  cmp(a.done == b.done, "runs/done");
  bool same_params = a.params.size() == b.params.size();
  for (std::size_t i = 0; same_params && i < a.params.size(); ++i)
    if (a.params[i].name != b.params[i].name || a.params[i].pointer != b.params[i].pointer ||
        !bits_equal(a.params[i].values, b.params[i].values))
      d.push_back("params/" + a.params[i].name);
  cmp(same_params, "params (names)");
  bool same_metric_names = a.metric_specs.size() == b.metric_specs.size();
  for (std::size_t m = 0; same_metric_names && m < a.metric_specs.size(); ++m) {
    if (a.metric_specs[m].name != b.metric_specs[m].name) {
      same_metric_names = false;
      break;
    }
    if (!bits_equal(a.metrics[m], b.metrics[m])) d.push_back("metrics/" + a.metric_specs[m].name);
  }
  cmp(same_metric_names, "metrics (names)");
  return d;
}

// ---- partial file ----------------------------------------------------------------------------

fs::path PartialFile::side_dir(const fs::path& partial) {
  return fs::path(partial.string() + ".d");
}

fs::path PartialFile::side_file(const fs::path& partial, std::uint64_t sample) {
  return side_dir(partial) / (sample_group_name(sample) + ".h5");
}

void PartialFile::write_side_file(const fs::path& partial, std::uint64_t sample,
                                  std::span<const Trajectory> trajectories) {
  fs::create_directories(side_dir(partial));
  const fs::path final_name = side_file(partial, sample);
  const fs::path tmp = final_name.string() + ".tmp";
  {
    h5::Handle tf = h5::create_file(tmp);
    write_trajectories(tf, sample, trajectories, h5::Storage{false, 4});
  }
  fs::rename(tmp, final_name);
}

PartialFile PartialFile::create(const fs::path& partial, const Results& skeleton) {
  Results r = skeleton;
  if (r.created_utc.empty()) r.created_utc = now_utc();
  r.complete = false;
  const fs::path tmp = partial.string() + ".tmp";
  fs::remove_all(side_dir(partial));
  {
    h5::Handle f = h5::create_file(tmp);
    write_everything(f, r, h5::Storage{true, 0});
    h5::create_group(f, "trajectories");
  }
  fs::rename(tmp, partial);
  fs::create_directories(side_dir(partial));
  return open(partial);
}

PartialFile PartialFile::open(const fs::path& partial) {
  Results r = read_results(partial);
  h5::Handle f = h5::open_file(partial, true);
  return PartialFile(partial, std::move(r), std::move(f));
}

void PartialFile::write(std::span<const SampleRows> batch) {
  if (!file_.valid()) throw std::logic_error("partial file is closed");
  const std::uint64_t V = r_.variants.size();
  h5::Handle runs = h5::open_group(file_, "runs");
  h5::Handle status = h5::open_dataset(runs, "status");
  h5::Handle wall = h5::open_dataset(runs, "wall_time_s");
  h5::Handle message = h5::open_dataset(runs, "message");
  h5::Handle done = h5::open_dataset(runs, "done");
  h5::Handle mgroup = h5::open_group(file_, "metrics");
  std::vector<h5::Handle> mdsets;
  for (const auto& spec : r_.metric_specs) mdsets.push_back(h5::open_dataset(mgroup, spec.name));
  h5::Handle stype = h5::string_type(kMessageLength);

  // 1. Rows (and kept trajectories as whole side files renamed into place). Each run of
  //    consecutive samples (the runner's and the MPI ranks' blocks are consecutive) is one
  //    hyperslab write per dataset: the per-call cost, not the bytes, bounds the writer
  //    (docs/cluster.md). Stable order: a sample given twice keeps its last rows, as before.
  std::vector<const SampleRows*> order;
  for (const auto& s : batch) {
    if (s.sample >= r_.sample_count || s.runs.size() != V)
      throw std::invalid_argument("sample rows out of range");
    for (const auto& run : s.runs)
      if (run.metrics.size() != r_.metric_specs.size())
        throw std::invalid_argument("metric count of a run");
    order.push_back(&s);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const SampleRows* a, const SampleRows* b) { return a->sample < b->sample; });
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;  // [first sample, count]
  for (const SampleRows* s : order) {
    const std::uint64_t first = s->sample * V;
    for (std::uint64_t v = 0; v < V; ++v) {
      const auto& run = s->runs[v];
      const std::uint64_t k = first + v;
      r_.status[k] = run.status;
      r_.wall_time_s[k] = run.wall_time_s;
      r_.message[k] = run.message.substr(0, kMessageLength);
      for (std::size_t m = 0; m < mdsets.size(); ++m) r_.metrics[m][k] = run.metrics[m];
    }
    if (!ranges.empty() && ranges.back().first + ranges.back().second == s->sample)
      ++ranges.back().second;
    else
      ranges.emplace_back(s->sample, 1);
  }
  for (const auto& [sample, count] : ranges) {
    const std::uint64_t first = sample * V, n = count * V;
    std::vector<char> msg(n * kMessageLength, '\0');
    for (std::uint64_t i = 0; i < n; ++i)
      std::memcpy(msg.data() + i * kMessageLength, r_.message[first + i].data(),
                  r_.message[first + i].size());
    h5::write_rows(status, H5T_NATIVE_INT32, first, n, 1, r_.status.data() + first);
    h5::write_rows(wall, H5T_NATIVE_DOUBLE, first, n, 1, r_.wall_time_s.data() + first);
    h5::write_rows(message, stype, first, n, 1, msg.data());
    for (std::size_t m = 0; m < mdsets.size(); ++m)
      h5::write_rows(mdsets[m], H5T_NATIVE_DOUBLE, first, n, 1, r_.metrics[m].data() + first);
  }
  for (const SampleRows* s : order)
    if (!s->trajectories.empty()) write_side_file(path_, s->sample, s->trajectories);
  h5::flush(file_);
  // 2. Only then the done flags: a flag set on disk always has its rows before it.
  for (const auto& [sample, count] : ranges) {
    const std::uint64_t first = sample * V, n = count * V;
    const std::vector<std::uint8_t> ones(n, 1);
    h5::write_rows(done, H5T_NATIVE_UINT8, first, n, 1, ones.data());
    std::fill_n(r_.done.begin() + static_cast<std::ptrdiff_t>(first), n, 1);
  }
  h5::flush(file_);
}

void PartialFile::close() {
  file_.reset();
}

void PartialFile::finalize(const fs::path& out) {
  close();
  Results r = read_results(path_);  // what is on disk, not what we believe
  r.complete = true;
  std::vector<TrajectorySource> sources;
  const fs::path dir = side_dir(path_);
  if (fs::exists(dir)) {
    std::vector<std::pair<std::uint64_t, fs::path>> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      const auto name = e.path().filename().string();
      if (e.path().extension() != ".h5" || name.rfind("sample_", 0) != 0) continue;
      const auto k = std::stoull(name.substr(7));
      if (k < r.sample_count && r.sample_done(k)) files.emplace_back(k, e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& [k, p] : files) sources.push_back({p, "/", ""});
  }
  const fs::path tmp = out.string() + ".tmp";
  write_results(tmp, r, sources);
  fs::rename(tmp, out);
  fs::remove(path_);
  fs::remove_all(dir);
}

// ---- merge -------------------------------------------------------------------------------------

void merge_results(std::span<const fs::path> inputs, const fs::path& out) {
  if (inputs.empty()) throw std::invalid_argument("merge: no input files");
  std::vector<Results> in;
  for (const auto& p : inputs) in.push_back(read_results(p));
  Results m = in[0];
  for (std::size_t i = 1; i < in.size(); ++i) {
    if (in[i].study_sha256 != m.study_sha256)
      throw std::runtime_error("merge: " + inputs[i].string() + " comes from another study (" +
                               in[i].study_sha256 + " vs " + m.study_sha256 + ")");
    if (in[i].run_count() != m.run_count() || in[i].git_commit != m.git_commit ||
        in[i].engine_version != m.engine_version)
      throw std::runtime_error("merge: " + inputs[i].string() +
                               " was written by another engine build or has another shape");
  }
  const std::uint64_t n = m.run_count();
  std::vector<int> owner(n, -1);
  for (std::size_t i = 0; i < in.size(); ++i)
    for (std::uint64_t k = 0; k < n; ++k)
      if (in[i].done[k]) {
        if (owner[k] >= 0)
          throw std::runtime_error("merge: run " + std::to_string(k) + " is in both " +
                                   inputs[owner[k]].string() + " and " + inputs[i].string());
        owner[k] = static_cast<int>(i);
      }
  std::uint64_t missing = 0, first_missing = 0;
  for (std::uint64_t k = 0; k < n; ++k)
    if (owner[k] < 0 && missing++ == 0) first_missing = k;
  if (missing)
    throw std::runtime_error("merge: " + std::to_string(missing) +
                             " runs are in no input (first: run " + std::to_string(first_missing) +
                             ", sample " + std::to_string(first_missing / m.variants.size()) + ")");
  for (std::uint64_t k = 0; k < n; ++k) {
    const Results& s = in[static_cast<std::size_t>(owner[k])];
    m.status[k] = s.status[k];
    m.wall_time_s[k] = s.wall_time_s[k];
    m.message[k] = s.message[k];
    m.done[k] = 1;
    for (std::size_t j = 0; j < m.metrics.size(); ++j) m.metrics[j][k] = s.metrics[j][k];
  }
  m.shard = "0/1";
  m.complete = true;
  m.created_utc = now_utc();
  // Kept trajectories in sample order, as a single-machine run writes them.
  std::vector<std::pair<std::uint64_t, TrajectorySource>> found;
  for (const auto& p : inputs) {
    h5::Handle f = h5::open_file(p, false);
    h5::Handle g = h5::open_group(f, "trajectories");
    for (const auto& name : h5::child_names(g))
      if (name.rfind("sample_", 0) == 0)
        found.push_back({std::stoull(name.substr(7)), {p, "/trajectories", name}});
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<TrajectorySource> sources;
  for (auto& [k, src] : found) sources.push_back(std::move(src));
  const fs::path tmp = out.string() + ".tmp";
  write_results(tmp, m, sources);
  fs::rename(tmp, out);
}

}  // namespace quadmc::io
