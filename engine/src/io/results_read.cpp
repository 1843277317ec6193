// Reading the results file: every attribute and dataset, each dataset's shape checked against the
// file's own sample_count and variant_count, so a damaged or crafted file gives a message naming
// what is wrong instead of a crash or a silent misreading.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include "layout.hpp"

namespace quadmc::io {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void bad(const fs::path& p, const std::string& what) {
  throw std::runtime_error(p.string() + ": " + what +
                           " (damaged or not written by quadmc; a .partial can be resumed with "
                           "`quadmc run ... --resume`, which re-flies what is damaged)");
}

std::vector<VariantInfo> read_variants(const fs::path& p, hid_t runs, std::uint64_t V,
                                       std::uint32_t& reference) {
  h5::Handle d = h5::open_dataset(runs, "variants");
  h5::expect_shape(d, "runs/variants", {V});
  h5::Handle ft(H5Dget_type(d), H5Tclose, "type of runs/variants");
  if (H5Tget_class(ft) != H5T_COMPOUND) bad(p, "runs/variants is not a compound dataset");
  const int name_index = H5Tget_member_index(ft, "name");
  if (name_index < 0) bad(p, "runs/variants has no name field");
  h5::Handle nt(H5Tget_member_type(ft, static_cast<unsigned>(name_index)), H5Tclose,
                "type of runs/variants name");
  if (H5Tget_class(nt) != H5T_STRING || H5Tis_variable_str(nt) > 0)
    bad(p, "runs/variants name is not a fixed-length string");
  const std::size_t len = H5Tget_size(nt);
  if (len == 0 || len > (1u << 20)) bad(p, "runs/variants name field has an implausible size");
  const std::size_t nf = kFactorNames.size(), size = len + nf + 1;
  std::vector<char> buf(V * size, '\0');
  h5::Handle t = layout::variant_type(len);
  if (V) h5::check(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read runs/variants");
  std::vector<VariantInfo> out;
  std::uint64_t references = 0;
  for (std::size_t v = 0; v < V; ++v) {
    const char* rec = buf.data() + v * size;
    VariantInfo vi;
    vi.name.assign(rec, strnlen(rec, len));
    for (std::size_t i = 0; i < nf; ++i) layout::set_factor(vi.factors, i, rec[len + i] != 0);
    if (rec[len + nf]) {
      reference = static_cast<std::uint32_t>(v);
      ++references;
    }
    out.push_back(vi);
  }
  if (V && references != 1)
    bad(p, "runs/variants marks " + std::to_string(references) + " reference variants, not 1");
  return out;
}

}  // namespace

Results read_results(const fs::path& p) {
  h5::Handle f = h5::open_file(p, false);
  if (!h5::has_attr(f, "format") || h5::attr_string(f, "format") != kFormatName)
    throw std::runtime_error(p.string() +
                             " is not a quadmc results file (no format = " + kFormatName + ")");
  Results r;
  r.format_version = h5::attr_int(f, "format_version");
  if (r.format_version != kFormatVersion && r.format_version != 1)
    throw std::runtime_error(p.string() + " has format_version " +
                             std::to_string(r.format_version) +
                             "; this engine reads versions 1 to " + std::to_string(kFormatVersion));
  // Files without the attribute predate it: numerics version 1 (schemas/results.md).
  r.numerics_version =
      h5::has_attr(f, "numerics_version") ? h5::attr_int(f, "numerics_version") : 1;
  r.engine_version = h5::attr_string(f, "engine_version");
  r.git_commit = h5::attr_string(f, "git_commit");
  r.created_utc = h5::attr_string(f, "created_utc");
  r.study_name = h5::attr_string(f, "study_name");
  r.study_json = h5::attr_string(f, "study_json");
  r.study_sha256 = h5::attr_string(f, "study_sha256");
  if (h5::has_attr(f, "study_warnings")) r.study_warnings = h5::attr_string(f, "study_warnings");
  r.seed = h5::attr_u64(f, "seed");
  r.shard = h5::attr_string(f, "shard");
  r.complete = h5::attr_int(f, "complete") != 0;
  r.sample_count = h5::attr_u64(f, "sample_count");
  const std::uint64_t V = h5::attr_u64(f, "variant_count");
  r.trajectory_samples = h5::attr_u64s(f, "trajectory_samples");
  if (V == 0 || V > (1u << 20)) bad(p, "variant_count " + std::to_string(V) + " is implausible");
  std::uint64_t n = 0;
  if (__builtin_mul_overflow(r.sample_count, V, &n))
    bad(p, "sample_count x variant_count overflows");

  h5::Handle runs = h5::open_group(f, "runs");
  r.variants = read_variants(p, runs, V, r.reference_variant);
  r.run_id = h5::read_vector<std::uint64_t>(runs, "run_id", n);
  r.sample_id = h5::read_vector<std::uint64_t>(runs, "sample_id", n);
  r.variant_id = h5::read_vector<std::uint32_t>(runs, "variant_id", n);
  r.status = h5::read_vector<std::int32_t>(runs, "status", n);
  r.wall_time_s = h5::read_vector<double>(runs, "wall_time_s", n);
  r.message = h5::read_strings(runs, "message", n);
  r.done = h5::read_vector<std::uint8_t>(runs, "done", n);
  if (r.format_version >= 2)
    r.checksum = h5::read_vector<std::uint64_t>(runs, "checksum", r.sample_count);
  for (std::uint64_t k = 0; k < n; ++k)
    if (r.run_id[k] != k || r.sample_id[k] != k / V || r.variant_id[k] != k % V)
      bad(p, "runs/run_id, sample_id or variant_id of row " + std::to_string(k) +
                 " break the row order run_id = sample_id * V + variant_id");
  {
    h5::Handle d = h5::open_dataset(runs, "status");
    r.status_names = h5::attr_strings(d, "names");
  }
  h5::Handle params = h5::open_group(f, "params");
  for (const auto& name : h5::attr_strings(params, "names")) {
    ParamColumn c;
    c.name = name;
    c.values = h5::read_vector<double>(params, name, n);
    h5::Handle d = h5::open_dataset(params, name);
    c.pointer = h5::attr_string(d, "pointer");
    c.describe = h5::attr_string(d, "describe");
    r.params.push_back(std::move(c));
  }
  if (h5::exists(f, "design")) {
    h5::Handle design = h5::open_group(f, "design");
    r.design_columns = h5::attr_strings(design, "columns");
    h5::Handle d = h5::open_dataset(design, "unit_point");
    h5::expect_shape(d, "design/unit_point", {r.sample_count, r.design_columns.size()});
    r.design_points = h5::read_vector<double>(design, "unit_point");
  }
  h5::Handle metrics = h5::open_group(f, "metrics");
  for (const auto& name : h5::attr_strings(metrics, "names")) {
    h5::Handle d = h5::open_dataset(metrics, name);
    r.metric_specs.push_back({name, h5::attr_string(d, "units"), h5::attr_string(d, "definition")});
    r.metrics.push_back(h5::read_vector<double>(metrics, name, n));
  }
  return r;
}

void probe_results(const fs::path& p) {
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0) return;  // cannot probe: the caller reads it in-process
  if (pid == 0) {
    try {
      (void)read_results(p);
      h5::Handle f = h5::open_file(p, false);
      h5::Handle g = h5::open_group(f, "trajectories");
      for (const auto& name : h5::child_names(g))
        (void)read_trajectories(g.get(), std::stoull(name.substr(7)));
    } catch (...) {  // a clean error: the caller's own read reports it
    }
    std::error_code ec;
    const fs::path side(p.string() + ".d");
    if (fs::is_directory(side, ec))
      for (const auto& e : fs::directory_iterator(side, ec)) {
        try {
          const auto name = e.path().stem().string();
          if (e.path().extension() != ".h5" || name.rfind("sample_", 0) != 0) continue;
          h5::Handle f = h5::open_file(e.path(), false);
          (void)read_trajectories(f.get(), std::stoull(name.substr(7)));
        } catch (...) {
        }
      }
    ::_exit(0);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // The child exits 0 whenever its reads return or throw; anything else (a signal, or a checker
  // such as AddressSanitizer ending it on a bad memory access inside HDF5) means the library
  // cannot read this file safely.
  if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0)) {
    const std::string how = WIFSIGNALED(status) ? std::string(strsignal(WTERMSIG(status)))
                                                : "the reader stopped with exit status " +
                                                      std::to_string(WEXITSTATUS(status));
    throw std::runtime_error(p.string() + " is damaged: reading it crashes the HDF5 library (" +
                             how + "); a .partial cannot be resumed: start over with --force");
  }
}

std::vector<Trajectory> read_trajectories(const fs::path& p, std::uint64_t sample) {
  h5::Handle f = h5::open_file(p, false);
  h5::Handle g = h5::open_group(f, "trajectories");
  return read_trajectories(g.get(), sample);
}

}  // namespace quadmc::io
