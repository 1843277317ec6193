#pragma once
// Thin RAII layer over the HDF5 C API: handles that close themselves, errors as exceptions with
// the file and object named, and typed helpers for the 1-D datasets and attributes the results
// file is made of. Debian's HDF5 is not thread-safe: only one thread may call into this at a time.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace quadmc::io::h5 {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close, const std::string& what);  // throws if id < 0
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();  // closes, ignoring failure (destructors, error paths)
  // Closes and throws Error(what) if the close failed: for files, whose close writes the
  // metadata cache -- a full disk shows there.
  void close(const std::string& what);

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// Throws Error(what + the innermost HDF5 error, e.g. the errno of a failed write) when status < 0.
void check(herr_t status, const std::string& what);
// The innermost message of HDF5's current error stack ("" when empty): where an operating
// system error (ENOSPC, EAGAIN of a lock, EACCES) is named.
std::string error_detail();

// Files. `create_file`: exclusive (fails if `p` exists), built in memory and written whole on
// close (the close's result must be checked: Handle::close). HDF5 1.8 object format: every metadata
// block carries a checksum, so a damaged header is an error, not a crash. Closing semantics "semi":
// closing a file with objects still open fails instead of silently keeping it open. Silences
// HDF5's own error printing (we throw instead).
Handle create_file(const std::filesystem::path& p);
Handle open_file(const std::filesystem::path& p, bool writable);
// H5Fflush, then fsync of the file's descriptor: on disk, not just in the page cache.
void flush(hid_t file);
// H5Fflush only: handed to the operating system (it survives the process being killed, not a
// power loss until the next flush()).
void flush_to_os(hid_t file);

Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
Handle open_dataset(hid_t parent, const std::string& name);
bool exists(hid_t parent, const std::string& path);
std::vector<std::string> child_names(hid_t group);  // creation order when tracked, else by name

template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return H5T_NATIVE_UINT8;
  else
    static_assert(sizeof(T) == 0, "unsupported element type");
}

// How a dataset is stored. `crash_safe`: contiguous and allocated (and filled) at creation, so
// later writes change raw data only, never HDF5 metadata -- a process killed mid-write leaves a
// readable file. Otherwise chunked, shuffled, deflated and Fletcher32-checksummed (the final,
// compact file: a damaged chunk is a read error, never a wrong value).
struct Storage {
  bool crash_safe = false;
  int deflate_level = 4;
};

// A dataset of shape (rows) or (rows, width) of a native type, optionally with a fill value.
Handle create_dataset(hid_t parent, const std::string& name, hid_t type, std::uint64_t rows,
                      std::uint64_t width, const Storage& storage, const void* fill = nullptr);

// Fixed-length (NUL-padded) strings of `length` bytes.
Handle string_type(std::size_t length);

// Writes/reads `rows` rows starting at `first` (whole rows of width `width`).
void write_rows(hid_t dset, hid_t mem_type, std::uint64_t first, std::uint64_t rows,
                std::uint64_t width, const void* data);
void read_rows(hid_t dset, hid_t mem_type, std::uint64_t first, std::uint64_t rows,
               std::uint64_t width, void* data);
std::vector<std::uint64_t> shape(hid_t dset);
// Throws Error naming `name` unless the dataset has exactly this shape.
void expect_shape(hid_t dset, const std::string& name, const std::vector<std::uint64_t>& want);

template <class T>
void write_vector(hid_t parent, const std::string& name, std::span<const T> v,
                  const Storage& storage, std::uint64_t width = 1, const T* fill = nullptr) {
  Handle d = create_dataset(parent, name, native_type<T>(), v.size() / width, width, storage, fill);
  if (!v.empty()) write_rows(d, native_type<T>(), 0, v.size() / width, width, v.data());
}
// Reads a whole dataset; `rows` (when given) is the number of rows it must have.
template <class T>
std::vector<T> read_vector(hid_t parent, const std::string& name,
                           std::optional<std::uint64_t> rows = std::nullopt) {
  Handle d = open_dataset(parent, name);
  const auto sh = shape(d);
  if (rows && (sh.empty() || sh[0] != *rows || sh.size() > 2))
    throw Error("dataset " + name + " has " + (sh.empty() ? "no" : std::to_string(sh[0])) +
                " rows, expected " + std::to_string(*rows) + " (damaged or inconsistent file)");
  std::uint64_t n = 1;
  for (auto s : sh) n *= s;
  std::vector<T> v(n);
  if (n) check(H5Dread(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
  return v;
}

// Fixed-length string column.
void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& v,
                   std::size_t length, const Storage& storage);
std::vector<std::string> read_strings(hid_t parent, const std::string& name,
                                      std::optional<std::uint64_t> rows = std::nullopt);

// Attributes on any object. Strings are variable-length UTF-8 (h5py reads them as str).
void set_attr(hid_t obj, const std::string& name, const std::string& value);
void set_attr(hid_t obj, const std::string& name, const char* value);
void set_attr(hid_t obj, const std::string& name, double value);
void set_attr(hid_t obj, const std::string& name, std::int64_t value);
void set_attr(hid_t obj, const std::string& name, const std::vector<std::string>& values);
void set_attr_u64(hid_t obj, const std::string& name, std::uint64_t value);
void set_attr_u64s(hid_t obj, const std::string& name, const std::vector<std::uint64_t>& values);
bool has_attr(hid_t obj, const std::string& name);
std::string attr_string(hid_t obj, const std::string& name);
double attr_double(hid_t obj, const std::string& name);
std::int64_t attr_int(hid_t obj, const std::string& name);
std::vector<std::string> attr_strings(hid_t obj, const std::string& name);
std::uint64_t attr_u64(hid_t obj, const std::string& name);
std::vector<std::uint64_t> attr_u64s(hid_t obj, const std::string& name);

}  // namespace quadmc::io::h5
