#include "quadmc/io/h5.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace quadmc::io::h5 {
namespace {

void silence_hdf5() {
  static const bool once = [] {
    // No cleanup at exit: HDF5 1.10 crashes there (H5F__close_cb) on a file whose close failed,
    // e.g. on a full disk. Every file we write is closed, checked, before we exit.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

Handle plist(hid_t cls) {
  return Handle(H5Pcreate(cls), H5Pclose, "property list");
}

Handle scalar_space() {
  return Handle(H5Screate(H5S_SCALAR), H5Sclose, "scalar dataspace");
}

Handle vl_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(t, H5T_VARIABLE), "string type size");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "string type cset");
  return t;
}

// Object headers without timestamps: two files written from the same data are byte-comparable.
Handle object_plist(hid_t cls) {
  Handle p = plist(cls);
  check(H5Pset_obj_track_times(p, false), "track times");
  return p;
}

Handle attribute_for_write(hid_t obj, const std::string& name, hid_t type, hid_t space) {
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "delete " + name);
  return Handle(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                "attribute " + name);
}

// HDF5 1.8 object format (not 1.10+: its superblock marks a file open for writing, so a killed
// writer's partial file could not be reopened without h5clear), file close "semi".
Handle file_access() {
  Handle fapl = plist(H5P_FILE_ACCESS);
  check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18), "format bounds");
  check(H5Pset_fclose_degree(fapl, H5F_CLOSE_SEMI), "close degree");
  return fapl;
}

herr_t innermost(unsigned n, const H5E_error2_t* e, void* out) {
  auto& s = *static_cast<std::string*>(out);
  // The innermost entry is the first walked upward; an entry naming errno wins over it.
  const std::string desc = e->desc ? e->desc : "";
  if (n == 0 || (desc.find("errno") != std::string::npos && s.find("errno") == std::string::npos))
    s = desc;
  return 0;
}

Handle open_attr(hid_t obj, const std::string& name) {
  return Handle(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, "attribute " + name);
}

}  // namespace

Handle::Handle(hid_t id, Closer close, const std::string& what) : id_(id), close_(close) {
  if (id < 0) {
    const auto d = error_detail();
    throw Error("HDF5: cannot open or create " + what + (d.empty() ? "" : " (" + d + ")"));
  }
}

void Handle::close(const std::string& what) {
  if (id_ < 0) return;
  const hid_t id = id_;
  id_ = -1;
  check(close_ ? close_(id) : 0, "close " + what);
}

std::string error_detail() {
  std::string s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &s);
  return s;
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = -1;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) {
    const auto d = error_detail();
    throw Error("HDF5: failed: " + what + (d.empty() ? "" : " (" + d + ")"));
  }
}

Handle create_file(const std::filesystem::path& p) {
  silence_hdf5();
  Handle fcpl = plist(H5P_FILE_CREATE);
  // Creation order tracked so groups list children in the order written (h5dump reads naturally).
  check(H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "creation order");
  Handle fapl = file_access();
  // Built in memory, written to `p` whole when closed: a full disk then fails the close (an
  // error), never an operation half-way (HDF5 1.10 can crash inside H5Ocopy when its metadata
  // cache cannot write).
  check(H5Pset_fapl_core(fapl, 1 << 20, true), "in-memory file driver");
  return Handle(H5Fcreate(p.c_str(), H5F_ACC_EXCL, fcpl, fapl), H5Fclose, "file " + p.string());
}

Handle open_file(const std::filesystem::path& p, bool writable) {
  silence_hdf5();
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) throw Error("no such file: " + p.string());
  if (std::filesystem::is_directory(p, ec)) throw Error(p.string() + " is a directory, not a file");
  if (access(p.c_str(), writable ? R_OK | W_OK : R_OK) != 0)
    throw Error("cannot " + std::string(writable ? "write " : "read ") + p.string() + ": " +
                std::strerror(errno) + " (check its permissions and attributes: ls -l, lsattr)");
  Handle fapl = file_access();
  const hid_t id = H5Fopen(p.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
  if (id < 0) {
    const auto d = error_detail();
    // HDF5 locks a file while a process has it open for writing: say so rather than "damaged".
    if (d.find("lock") != std::string::npos)
      throw Error(p.string() +
                  " is open for writing by another process (a running `quadmc run`?): wait for "
                  "it to finish (" +
                  d + ")");
    throw Error("cannot open " + p.string() + ": not an HDF5 file, or damaged" +
                (d.empty() ? "" : " (" + d + ")"));
  }
  return Handle(id, H5Fclose, "file " + p.string());
}

void flush_to_os(hid_t file) {
  check(H5Fflush(file, H5F_SCOPE_LOCAL), "flush");
}

void flush(hid_t file) {
  flush_to_os(file);
  void* handle = nullptr;
  check(H5Fget_vfd_handle(file, H5P_DEFAULT, &handle), "file descriptor");
  if (fsync(*static_cast<int*>(handle)) != 0)
    throw Error(std::string("fsync of results file failed: ") + std::strerror(errno));
}

Handle create_group(hid_t parent, const std::string& name) {
  Handle gcpl = object_plist(H5P_GROUP_CREATE);
  check(H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "creation order");
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose,
                "group " + name);
}

Handle open_group(hid_t parent, const std::string& name) {
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose, "group " + name);
}

Handle open_dataset(hid_t parent, const std::string& name) {
  return Handle(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose, "dataset " + name);
}

bool exists(hid_t parent, const std::string& path) {
  // Walk the path one link at a time (H5Lexists requires every intermediate link to exist).
  std::string sofar;
  std::size_t start = 0;
  while (start <= path.size()) {
    const auto slash = path.find('/', start);
    const auto part =
        path.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (!part.empty()) {
      sofar += (sofar.empty() ? "" : "/") + part;
      if (H5Lexists(parent, sofar.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return true;
}

std::vector<std::string> child_names(hid_t group) {
  H5G_info_t info;
  check(H5Gget_info(group, &info), "group info");
  for (const H5_index_t index : {H5_INDEX_CRT_ORDER, H5_INDEX_NAME}) {
    std::vector<std::string> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const ssize_t n =
          H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
      if (n < 0) break;
      std::string s(static_cast<std::size_t>(n), '\0');
      H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, s.data(), s.size() + 1, H5P_DEFAULT);
      names.push_back(s);
    }
    if (names.size() == info.nlinks) return names;  // creation order is not tracked: by name
  }
  throw Error("HDF5: cannot list group members");
}

Handle create_dataset(hid_t parent, const std::string& name, hid_t type, std::uint64_t rows,
                      std::uint64_t width, const Storage& storage, const void* fill) {
  const int rank = width == 1 ? 1 : 2;
  const hsize_t dims[2] = {rows, width};
  Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose, "dataspace for " + name);
  Handle dcpl = object_plist(H5P_DATASET_CREATE);
  if (fill) check(H5Pset_fill_value(dcpl, type, fill), "fill value of " + name);
  if (storage.crash_safe) {
    check(H5Pset_layout(dcpl, H5D_CONTIGUOUS), "layout of " + name);
    check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "allocation of " + name);
    check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_ALLOC), "fill time of " + name);
  } else if (rows > 0) {
    // About 32 KiB per chunk of rows: good compression, cheap partial reads.
    const hsize_t row_bytes = std::max<hsize_t>(1, H5Tget_size(type) * width);
    const hsize_t chunk_rows = std::clamp<hsize_t>(32768 / row_bytes, 1, rows);
    const hsize_t chunk[2] = {chunk_rows, width};
    check(H5Pset_chunk(dcpl, rank, chunk), "chunks of " + name);
    check(H5Pset_shuffle(dcpl), "shuffle of " + name);
    check(H5Pset_deflate(dcpl, static_cast<unsigned>(storage.deflate_level)), "deflate " + name);
    check(H5Pset_fletcher32(dcpl), "checksum of " + name);
  }
  return Handle(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                H5Dclose, "dataset " + name);
}

Handle string_type(std::size_t length) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(t, length), "string size");
  check(H5Tset_strpad(t, H5T_STR_NULLPAD), "string padding");
  return t;
}

static void select_rows(hid_t dset, std::uint64_t first, std::uint64_t rows, std::uint64_t width,
                        Handle& file_space, Handle& mem_space) {
  file_space = Handle(H5Dget_space(dset), H5Sclose, "dataset space");
  const int rank = H5Sget_simple_extent_ndims(file_space);
  const hsize_t start[2] = {first, 0};
  const hsize_t count[2] = {rows, width};
  check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr),
        "row selection");
  mem_space = Handle(H5Screate_simple(rank, count, nullptr), H5Sclose, "memory space");
}

void write_rows(hid_t dset, hid_t mem_type, std::uint64_t first, std::uint64_t rows,
                std::uint64_t width, const void* data) {
  Handle fs, ms;
  select_rows(dset, first, rows, width, fs, ms);
  check(H5Dwrite(dset, mem_type, ms, fs, H5P_DEFAULT, data), "write rows");
}

void read_rows(hid_t dset, hid_t mem_type, std::uint64_t first, std::uint64_t rows,
               std::uint64_t width, void* data) {
  Handle fs, ms;
  select_rows(dset, first, rows, width, fs, ms);
  check(H5Dread(dset, mem_type, ms, fs, H5P_DEFAULT, data), "read rows");
}

std::vector<std::uint64_t> shape(hid_t dset) {
  Handle space(H5Dget_space(dset), H5Sclose, "dataset space");
  hsize_t dims[H5S_MAX_RANK];
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  check(rank, "dataset rank");
  return {dims, dims + rank};
}

void expect_shape(hid_t dset, const std::string& name, const std::vector<std::uint64_t>& want) {
  const auto got = shape(dset);
  if (got == want) return;
  auto str = [](const std::vector<std::uint64_t>& v) {
    std::string s = "(";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + ")";
  };
  throw Error("dataset " + name + " has shape " + str(got) + ", expected " + str(want) +
              " (damaged or inconsistent file)");
}

void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& v,
                   std::size_t length, const Storage& storage) {
  Handle t = string_type(length);
  std::vector<char> buf(v.size() * length, '\0');
  for (std::size_t i = 0; i < v.size(); ++i)
    std::memcpy(buf.data() + i * length, v[i].data(), std::min(length, v[i].size()));
  Handle d = create_dataset(parent, name, t, v.size(), 1, storage);
  if (!v.empty()) write_rows(d, t, 0, v.size(), 1, buf.data());
}

std::vector<std::string> read_strings(hid_t parent, const std::string& name,
                                      std::optional<std::uint64_t> rows) {
  Handle d = open_dataset(parent, name);
  Handle ft(H5Dget_type(d), H5Tclose, "type of " + name);
  if (H5Tget_class(ft) != H5T_STRING || H5Tis_variable_str(ft) > 0)
    throw Error("dataset " + name + " is not a fixed-length string column");
  const std::size_t length = H5Tget_size(ft);
  const auto sh = shape(d);
  if (sh.size() != 1 || (rows && sh[0] != *rows))
    throw Error("dataset " + name + " has " + (sh.empty() ? "no" : std::to_string(sh[0])) +
                " rows" + (rows ? ", expected " + std::to_string(*rows) : std::string()) +
                " (damaged or inconsistent file)");
  const auto n = sh[0];
  Handle t = string_type(length);
  std::vector<char> buf(n * length, '\0');
  if (n) check(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read " + name);
  std::vector<std::string> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* p = buf.data() + i * length;
    v[i].assign(p, strnlen(p, length));
  }
  return v;
}

void set_attr(hid_t obj, const std::string& name, const std::string& value) {
  set_attr(obj, name, value.c_str());
}

void set_attr(hid_t obj, const std::string& name, const char* value) {
  Handle t = vl_string_type();
  Handle s = scalar_space();
  Handle a = attribute_for_write(obj, name, t, s);
  check(H5Awrite(a, t, &value), "write attribute " + name);
}

void set_attr(hid_t obj, const std::string& name, double value) {
  Handle s = scalar_space();
  Handle a = attribute_for_write(obj, name, H5T_IEEE_F64LE, s);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

void set_attr(hid_t obj, const std::string& name, std::int64_t value) {
  Handle s = scalar_space();
  Handle a = attribute_for_write(obj, name, H5T_STD_I64LE, s);
  check(H5Awrite(a, H5T_NATIVE_INT64, &value), "write attribute " + name);
}

void set_attr(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  Handle t = vl_string_type();
  const hsize_t n = values.size();
  // An empty list is a null dataspace (a zero-length simple one cannot be read back).
  Handle s(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL), H5Sclose, "attribute space");
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  Handle a = attribute_for_write(obj, name, t, s);
  if (n) check(H5Awrite(a, t, ptrs.data()), "write attribute " + name);
}

void set_attr_u64(hid_t obj, const std::string& name, std::uint64_t value) {
  Handle s = scalar_space();
  Handle a = attribute_for_write(obj, name, H5T_STD_U64LE, s);
  check(H5Awrite(a, H5T_NATIVE_UINT64, &value), "write attribute " + name);
}

void set_attr_u64s(hid_t obj, const std::string& name, const std::vector<std::uint64_t>& values) {
  const hsize_t n = values.size();
  Handle s(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL), H5Sclose, "attribute space");
  Handle a = attribute_for_write(obj, name, H5T_STD_U64LE, s);
  if (n) check(H5Awrite(a, H5T_NATIVE_UINT64, values.data()), "write attribute " + name);
}

std::uint64_t attr_u64(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  std::uint64_t v = 0;
  check(H5Aread(a, H5T_NATIVE_UINT64, &v), "read attribute " + name);
  return v;
}

std::vector<std::uint64_t> attr_u64s(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  Handle space(H5Aget_space(a), H5Sclose, "attribute space");
  const auto n = H5Sget_simple_extent_npoints(space);
  std::vector<std::uint64_t> v(n > 0 ? static_cast<std::size_t>(n) : 0);
  if (!v.empty()) check(H5Aread(a, H5T_NATIVE_UINT64, v.data()), "read attribute " + name);
  return v;
}

bool has_attr(hid_t obj, const std::string& name) {
  return H5Aexists(obj, name.c_str()) > 0;
}

std::string attr_string(hid_t obj, const std::string& name) {
  const auto v = attr_strings(obj, name);
  if (v.size() != 1) throw Error("attribute " + name + " is not one string");
  return v[0];
}

std::vector<std::string> attr_strings(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  Handle ft(H5Aget_type(a), H5Tclose, "type of " + name);
  if (H5Tget_class(ft) != H5T_STRING) throw Error("attribute " + name + " is not a string");
  Handle space(H5Aget_space(a), H5Sclose, "attribute space");
  const auto npoints = H5Sget_simple_extent_npoints(space);
  const auto n = static_cast<std::size_t>(npoints > 0 ? npoints : 0);
  std::vector<std::string> out(n);
  if (n == 0) return out;
  if (H5Tis_variable_str(ft) > 0) {
    Handle t = vl_string_type();
    std::vector<char*> ptrs(n, nullptr);
    check(H5Aread(a, t, ptrs.data()), "read attribute " + name);
    for (std::size_t i = 0; i < n; ++i) out[i] = ptrs[i] ? ptrs[i] : "";
    H5Dvlen_reclaim(t, space, H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t len = H5Tget_size(ft);
    Handle t = string_type(len);
    std::vector<char> buf(n * len, '\0');
    check(H5Aread(a, t, buf.data()), "read attribute " + name);
    for (std::size_t i = 0; i < n; ++i)
      out[i].assign(buf.data() + i * len, strnlen(buf.data() + i * len, len));
  }
  return out;
}

double attr_double(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  double v = 0;
  check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
  return v;
}

std::int64_t attr_int(hid_t obj, const std::string& name) {
  Handle a = open_attr(obj, name);
  std::int64_t v = 0;
  check(H5Aread(a, H5T_NATIVE_INT64, &v), "read attribute " + name);
  return v;
}

}  // namespace quadmc::io::h5
