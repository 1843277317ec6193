#include "quadmc/mpi/wire.hpp"

#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace quadmc::mpi {
namespace {

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    const auto* p = reinterpret_cast<const std::byte*>(s.data());
    out_.insert(out_.end(), p, p + s.size());
  }
  void put(const std::vector<double>& v) {
    put<std::uint64_t>(v.size());
    const auto* p = reinterpret_cast<const std::byte*>(v.data());
    out_.insert(out_.end(), p, p + v.size() * sizeof(double));
  }
  std::vector<std::byte> take() { return std::move(out_); }

 private:
  std::vector<std::byte> out_;
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> in) : in_(in) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  std::string get_string() {
    const auto n = count(1);
    const auto* p = take(n);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  std::vector<double> get_doubles() {
    const auto n = count(sizeof(double));
    std::vector<double> v(n);
    if (n) std::memcpy(v.data(), take(n * sizeof(double)), n * sizeof(double));
    return v;
  }
  // A length prefix, checked against what is left so a corrupt one cannot allocate wildly.
  std::uint64_t count(std::size_t element_size) {
    const auto n = get<std::uint64_t>();
    if (n > (in_.size() - pos_) / element_size)
      throw std::runtime_error("mpi: malformed results message (a length past its end)");
    return n;
  }
  bool at_end() const { return pos_ == in_.size(); }

 private:
  const std::byte* take(std::size_t n) {
    if (n > in_.size() - pos_) throw std::runtime_error("mpi: truncated results message");
    const auto* p = in_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::span<const std::byte> in_;
  std::size_t pos_ = 0;
};

std::uint8_t factor_bits(const Factors& f) {
  return static_cast<std::uint8_t>(f.gyro | f.centripetal << 1 | f.drag << 2 | f.wind << 3 |
                                   f.rotor_inertia << 4);
}

Factors factors_from(std::uint8_t b) {
  Factors f;
  f.gyro = b & 1;
  f.centripetal = b & 2;
  f.drag = b & 4;
  f.wind = b & 8;
  f.rotor_inertia = b & 16;
  return f;
}

}  // namespace

std::vector<std::byte> pack(std::span<const io::SampleRows> samples) {
  Writer w;
  w.put<std::uint64_t>(samples.size());
  for (const auto& s : samples) {
    w.put<std::uint64_t>(s.sample);
    w.put<std::uint64_t>(s.checksum);
    w.put<std::uint64_t>(s.runs.size());
    for (const auto& r : s.runs) {
      w.put<std::int32_t>(r.status);
      w.put<double>(r.wall_time_s);
      w.put(r.message);
      w.put(r.metrics);
    }
    w.put<std::uint64_t>(s.trajectories.size());
    for (const auto& t : s.trajectories) {
      w.put(t.variant);
      w.put<std::uint8_t>(factor_bits(t.factors));
      w.put<std::uint64_t>(t.signals.size());
      for (const auto& sig : t.signals) {
        w.put(sig.name);
        w.put(sig.units);
        w.put<std::uint64_t>(sig.width);
        w.put(sig.data);
      }
    }
  }
  return w.take();
}

std::vector<io::SampleRows> unpack(std::span<const std::byte> bytes) {
  Reader r(bytes);
  // Each element takes at least 8 bytes on the wire: the bound keeps count() meaningful.
  std::vector<io::SampleRows> out(r.count(8));
  for (auto& s : out) {
    s.sample = r.get<std::uint64_t>();
    s.checksum = r.get<std::uint64_t>();
    s.runs.resize(r.count(8));
    for (auto& run : s.runs) {
      run.status = r.get<std::int32_t>();
      run.wall_time_s = r.get<double>();
      run.message = r.get_string();
      run.metrics = r.get_doubles();
    }
    s.trajectories.resize(r.count(8));
    for (auto& t : s.trajectories) {
      t.variant = r.get_string();
      t.factors = factors_from(r.get<std::uint8_t>());
      t.signals.resize(r.count(8));
      for (auto& sig : t.signals) {
        sig.name = r.get_string();
        sig.units = r.get_string();
        sig.width = r.get<std::uint64_t>();
        sig.data = r.get_doubles();
      }
    }
  }
  if (!r.at_end()) throw std::runtime_error("mpi: malformed results message (trailing bytes)");
  return out;
}

}  // namespace quadmc::mpi
