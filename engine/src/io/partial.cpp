// The crash-safe partial file a run fills while it flies (results.hpp, schemas/results.md).
#include <algorithm>
#include <cstring>
#include <limits>

#include "layout.hpp"
#include "quadmc/io/durable.hpp"
#include "quadmc/io/fault.hpp"

namespace quadmc::io {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Forget sample k's rows (in memory): it will be flown again.
void mark_not_done(Results& r, std::uint64_t k) {
  const std::uint64_t V = r.variants.size();
  for (std::uint64_t i = k * V; i < (k + 1) * V; ++i) {
    r.done[i] = 0;
    r.status[i] = kStatusNotRun;
    r.wall_time_s[i] = kNaN;
    r.message[i].clear();
    for (auto& col : r.metrics) col[i] = kNaN;
  }
  r.checksum[k] = 0;
}

// The per-run results of `disk` on the study-determined rest of `expected`.
Results merge_onto(const Results& expected, const Results& disk) {
  Results r = expected;
  r.created_utc = disk.created_utc;
  r.status = disk.status;
  r.wall_time_s = disk.wall_time_s;
  r.message = disk.message;
  r.done = disk.done;
  r.checksum = disk.checksum;
  r.metrics = disk.metrics;
  return r;
}

// A side file (one sample_<K> group at its root), read whole: every chunk's Fletcher32 checked.
void read_side_file(const fs::path& p, std::uint64_t k) {
  h5::Handle f = h5::open_file(p, false);
  (void)read_trajectories(f.get(), k);
}

}  // namespace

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
  std::error_code ec;
  fs::remove(tmp, ec);
  try {
    h5::Handle tf = h5::create_file(tmp);
    write_trajectories(tf, sample, trajectories, h5::Storage{false, 4});
    tf.close(tmp.string());
    read_side_file(tmp, sample);  // read back (Fletcher32) before it counts
    durable_rename(tmp, final_name);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

PartialFile PartialFile::create(const fs::path& partial, const Results& skeleton) {
  Results r = skeleton;
  if (r.created_utc.empty()) r.created_utc = layout::now_utc();
  r.complete = false;
  r.checksum.assign(r.sample_count, 0);
  const fs::path tmp = partial.string() + ".tmp";
  durable_remove(tmp);  // a killed creation's leftover (the caller holds the output's lock)
  durable_remove(side_dir(partial));
  try {
    h5::Handle f = h5::create_file(tmp);
    layout::write_everything(f, r, h5::Storage{true, 0});
    h5::create_group(f, "trajectories").close("group /trajectories");
    f.close(tmp.string());
    durable_rename(tmp, partial);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fs::create_directories(side_dir(partial));
  fsync_dir(partial.parent_path().empty() ? fs::path(".") : partial.parent_path());
  PartialFile pf = open(partial, &r);
  pf.blank_messages_.assign(r.sample_count, true);  // just created: every message is the fill
  return pf;
}

PartialFile PartialFile::open(const fs::path& partial, const Results* expected) {
  const Results disk = read_results(partial);
  std::vector<std::string> repaired;
  Results r = disk;
  if (expected) {
    repaired = recomputable_differences(disk, *expected);
    r = merge_onto(*expected, disk);
  }
  std::vector<std::uint64_t> refly = damaged_samples(r);
  if (expected)  // a kept sample's side file must read back whole (Fletcher32), or it flies again
    for (const auto k : r.trajectory_samples)
      if (k < r.sample_count && r.sample_done(k)) {
        const fs::path side = side_file(partial, k);
        try {
          read_side_file(side, k);
        } catch (const std::exception&) {
          if (std::find(refly.begin(), refly.end(), k) == refly.end()) refly.push_back(k);
          std::error_code ec;
          fs::remove(side, ec);
        }
      }
  std::sort(refly.begin(), refly.end());
  for (const auto k : refly) mark_not_done(r, k);
  h5::Handle f = h5::open_file(partial, true);
  if (!refly.empty()) {  // on disk too, so that disk and memory agree until they are flown
    h5::Handle runs = h5::open_group(f, "runs");
    h5::Handle done = h5::open_dataset(runs, "done");
    h5::Handle sums = h5::open_dataset(runs, "checksum");
    const std::uint64_t V = r.variants.size();
    const std::vector<std::uint8_t> zeros(V, 0);
    const std::uint64_t zero = 0;
    for (const auto k : refly) {
      h5::write_rows(done, H5T_NATIVE_UINT8, k * V, V, 1, zeros.data());
      h5::write_rows(sums, H5T_NATIVE_UINT64, k, 1, 1, &zero);
    }
    h5::flush(f);
  }
  PartialFile pf(partial, std::move(r), std::move(f));
  pf.repaired_ = std::move(repaired);
  pf.refly_ = std::move(refly);
  return pf;
}

PartialFile::PartialFile(fs::path p, Results r, h5::Handle f)
    : path_(std::move(p)),
      r_(std::move(r)),
      file_(std::move(f)),
      blank_messages_(r_.sample_count, false) {
  h5::Handle runs = h5::open_group(file_, "runs");
  sets_.status = h5::open_dataset(runs, "status");
  sets_.wall_time_s = h5::open_dataset(runs, "wall_time_s");
  sets_.message = h5::open_dataset(runs, "message");
  sets_.done = h5::open_dataset(runs, "done");
  sets_.checksum = h5::open_dataset(runs, "checksum");
  sets_.message_type = h5::string_type(kMessageLength);
  h5::Handle mgroup = h5::open_group(file_, "metrics");
  for (const auto& spec : r_.metric_specs)
    sets_.metrics.push_back(h5::open_dataset(mgroup, spec.name));
}

void PartialFile::write(std::span<const SampleRows> batch) {
  if (!file_.valid()) throw std::logic_error("partial file is closed");
  if (batch.empty()) {  // the previous batch's done flags onto the disk
    if (unsynced_) h5::flush(file_);
    unsynced_ = false;
    return;
  }
  const std::uint64_t V = r_.variants.size();
  const std::size_t M = sets_.metrics.size();

  // 1. Rows, their checksum (and kept trajectories as whole side files renamed into place). Each
  //    run of consecutive samples (the runner's and the MPI ranks' blocks are consecutive) is one
  //    hyperslab write per dataset: the per-call cost, not the bytes, bounds the writer
  //    (docs/cluster.md). Stable order: a sample given twice keeps its last rows.
  std::vector<const SampleRows*> order;
  order.reserve(batch.size());
  for (const auto& s : batch) {
    if (s.sample >= r_.sample_count || s.runs.size() != V)
      throw std::invalid_argument("sample rows out of range");
    for (const auto& run : s.runs)
      if (run.metrics.size() != M) throw std::invalid_argument("metric count of a run");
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
      r_.message[k].assign(run.message, 0, kMessageLength);
      for (std::size_t m = 0; m < M; ++m) r_.metrics[m][k] = run.metrics[m];
    }
    // Hashed where it was flown (SampleRows::checksum), else here.
    r_.checksum[s->sample] = s->checksum ? s->checksum : sample_checksum(r_, s->sample);
    if (!ranges.empty() && ranges.back().first + ranges.back().second == s->sample)
      ++ranges.back().second;
    else
      ranges.emplace_back(s->sample, 1);
  }
  std::vector<char> msg;
  for (const auto& [sample, count] : ranges) {
    const std::uint64_t first = sample * V, n = count * V;
    h5::write_rows(sets_.status, H5T_NATIVE_INT32, first, n, 1, r_.status.data() + first);
    h5::write_rows(sets_.wall_time_s, H5T_NATIVE_DOUBLE, first, n, 1,
                   r_.wall_time_s.data() + first);
    // Messages are 256 of a row's ~430 bytes and empty for every run that flew well: rows whose
    // messages are all empty and are known to be all NUL on disk (the fill) are not rewritten.
    bool write_messages = false;
    for (std::uint64_t k = sample; k < sample + count && !write_messages; ++k)
      write_messages = !blank_messages_[k];
    for (std::uint64_t i = first; i < first + n && !write_messages; ++i)
      write_messages = !r_.message[i].empty();
    if (write_messages) {
      msg.assign(n * kMessageLength, '\0');
      for (std::uint64_t i = 0; i < n; ++i)
        std::memcpy(msg.data() + i * kMessageLength, r_.message[first + i].data(),
                    r_.message[first + i].size());
      h5::write_rows(sets_.message, sets_.message_type, first, n, 1, msg.data());
      for (std::uint64_t k = sample; k < sample + count; ++k) {
        bool blank = true;
        for (std::uint64_t i = k * V; i < (k + 1) * V; ++i) blank = blank && r_.message[i].empty();
        blank_messages_[k] = blank;
      }
    }
    for (std::size_t m = 0; m < M; ++m)
      h5::write_rows(sets_.metrics[m], H5T_NATIVE_DOUBLE, first, n, 1,
                     r_.metrics[m].data() + first);
    h5::write_rows(sets_.checksum, H5T_NATIVE_UINT64, sample, count, 1,
                   r_.checksum.data() + sample);
  }
  for (const SampleRows* s : order)
    if (!s->trajectories.empty()) write_side_file(path_, s->sample, s->trajectories);
  h5::flush(file_);  // fsynced: these rows, and the previous batch's done flags
  unsynced_ = false;
  fault::point("rows of a batch flushed");
  // 2. Only then the done flags: a flag set on disk always has its rows before it. Handed to the
  //    operating system now (a killed process loses nothing written), fsynced with the next batch
  //    or the next empty write (the batch loops give one within --flush-every's seconds).
  for (const auto& [sample, count] : ranges) {
    const std::uint64_t first = sample * V, n = count * V;
    const std::vector<std::uint8_t> ones(n, 1);
    h5::write_rows(sets_.done, H5T_NATIVE_UINT8, first, n, 1, ones.data());
    std::fill_n(r_.done.begin() + static_cast<std::ptrdiff_t>(first), n, 1);
  }
  h5::flush_to_os(file_);
  unsynced_ = true;
  fault::point("done flags of a batch flushed");
  fault::committed(order.size());
}

void PartialFile::close() {
  if (file_.valid() && unsynced_) h5::flush(file_);
  unsynced_ = false;
  sets_ = Datasets{};
  file_.close(path_.string());
}

void PartialFile::finalize(const fs::path& out) {
  close();
  // What is on disk, not what we believe, on the study-determined rest held in memory.
  const Results disk = read_results(path_);
  Results r = merge_onto(r_, disk);
  r.complete = true;
  if (const auto bad = damaged_samples(r); !bad.empty())
    throw std::runtime_error(path_.string() + ": sample " + std::to_string(bad.front()) +
                             " was damaged on disk after it was written (" +
                             std::to_string(bad.size()) +
                             " samples): run again with --resume to fly them again");
  for (std::uint64_t k = 0; k < r.sample_count; ++k)
    for (std::uint64_t i = k * r.variants.size(); i < (k + 1) * r.variants.size(); ++i)
      if (r.done[i] != r_.done[i])
        throw std::runtime_error(path_.string() + ": done flags changed on disk while running");
  std::vector<TrajectorySource> sources;
  const fs::path dir = side_dir(path_);
  if (fs::exists(dir)) {
    std::vector<std::pair<std::uint64_t, fs::path>> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      const auto name = e.path().filename().string();
      if (e.path().extension() != ".h5" || name.rfind("sample_", 0) != 0) continue;
      std::uint64_t k = 0;
      try {
        k = std::stoull(name.substr(7));
      } catch (const std::exception&) {
        continue;  // not ours
      }
      if (k < r.sample_count && r.sample_done(k)) files.emplace_back(k, e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& [k, p] : files) sources.push_back({p, "/", ""});
  }
  write_results_durably(out, r, sources);
  durable_remove(path_);
  durable_remove(dir);
}

}  // namespace quadmc::io
