#pragma once
// Thin RAII layer over the HDF5 C API: handles that close themselves, errors as exceptions with
// the file and object named, and typed helpers for the 1-D datasets and attributes the results
// file is made of. Debian's HDF5 is not thread-safe: only one thread may call into this at a time.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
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
  void reset();

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// Throws Error(what) when status < 0.
void check(herr_t status, const std::string& what);

// Files. `create` truncates. Silences HDF5's own error printing (we throw instead).
Handle create_file(const std::filesystem::path& p);
Handle open_file(const std::filesystem::path& p, bool writable);
void flush(hid_t file);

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
// readable file. Otherwise chunked, shuffled and deflated (the final, compact file).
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

template <class T>
void write_vector(hid_t parent, const std::string& name, std::span<const T> v,
                  const Storage& storage, std::uint64_t width = 1, const T* fill = nullptr) {
  Handle d = create_dataset(parent, name, native_type<T>(), v.size() / width, width, storage, fill);
  if (!v.empty()) write_rows(d, native_type<T>(), 0, v.size() / width, width, v.data());
}
template <class T>
std::vector<T> read_vector(hid_t parent, const std::string& name) {
  Handle d = open_dataset(parent, name);
  std::uint64_t n = 1;
  for (auto s : shape(d)) n *= s;
  std::vector<T> v(n);
  if (n) check(H5Dread(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
  return v;
}

// Fixed-length string column.
void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& v,
                   std::size_t length, const Storage& storage);
std::vector<std::string> read_strings(hid_t parent, const std::string& name);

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
