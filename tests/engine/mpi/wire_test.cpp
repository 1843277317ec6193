// The worker -> rank 0 message: every value of a finished sample arrives with its bits.
#include "quadmc/mpi/wire.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace quadmc::mpi {
namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::vector<io::SampleRows> example() {
  io::SampleRows a;
  a.sample = 41;
  a.checksum = 0x8000000000000001ull;
  a.runs.push_back({0, 0.125, "", {1.0, -0.0, std::numeric_limits<double>::quiet_NaN()}});
  a.runs.push_back({2, 3.5, "tilt: rotor axis . Yg = -0.1", {std::nextafter(1.0, 2.0), 1e-310}});
  io::Trajectory t;
  t.variant = "gyro+wind";
  t.factors.gyro = t.factors.wind = true;
  t.signals.push_back({"t", "s", 1, {0.0, 0.01, 0.02}});
  t.signals.push_back({"position", "m", 3, {1, 2, 3, 4, 5, 6}});
  a.trajectories.push_back(t);
  io::SampleRows b;
  b.sample = 0;
  b.runs.push_back({-1, 0.0, std::string(300, 'x'), {}});
  return {a, b};
}

TEST(Wire, RoundTripKeepsEveryBit) {
  const auto in = example();
  const auto out = unpack(pack(in));
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].sample, in[i].sample);
    EXPECT_EQ(out[i].checksum, in[i].checksum);
    ASSERT_EQ(out[i].runs.size(), in[i].runs.size());
    for (std::size_t r = 0; r < in[i].runs.size(); ++r) {
      EXPECT_EQ(out[i].runs[r].status, in[i].runs[r].status);
      EXPECT_EQ(out[i].runs[r].message, in[i].runs[r].message);
      EXPECT_TRUE(same_bits({out[i].runs[r].wall_time_s}, {in[i].runs[r].wall_time_s}));
      EXPECT_TRUE(same_bits(out[i].runs[r].metrics, in[i].runs[r].metrics));  // NaN, -0, subnormal
    }
    ASSERT_EQ(out[i].trajectories.size(), in[i].trajectories.size());
    for (std::size_t t = 0; t < in[i].trajectories.size(); ++t) {
      const auto &x = out[i].trajectories[t], &y = in[i].trajectories[t];
      EXPECT_EQ(x.variant, y.variant);
      EXPECT_EQ(x.factors, y.factors);
      ASSERT_EQ(x.signals.size(), y.signals.size());
      for (std::size_t s = 0; s < y.signals.size(); ++s) {
        EXPECT_EQ(x.signals[s].name, y.signals[s].name);
        EXPECT_EQ(x.signals[s].units, y.signals[s].units);
        EXPECT_EQ(x.signals[s].width, y.signals[s].width);
        EXPECT_TRUE(same_bits(x.signals[s].data, y.signals[s].data));
      }
    }
  }
}

TEST(Wire, EmptyBatch) {
  EXPECT_TRUE(unpack(pack({})).empty());
}

TEST(Wire, TruncatedOrPaddedMessagesAreRejected) {
  const auto bytes = pack(example());
  for (const std::size_t cut : {std::size_t{1}, std::size_t{9}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(unpack(std::span(bytes).first(cut)), std::runtime_error) << cut;
  auto padded = bytes;
  padded.push_back(std::byte{0});
  EXPECT_THROW(unpack(padded), std::runtime_error);
}

}  // namespace
}  // namespace quadmc::mpi
