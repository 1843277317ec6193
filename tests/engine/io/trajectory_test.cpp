#include "quadmc/io/trajectory.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "io";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  return p;
}

Trajectory two_rows() {
  Trajectory t;
  t.variant = "full";
  t.factors = {true, true, true, true, false};
  t.signals = {{"t", "s", 1, {0.0, 0.01}},
               {"euler", "rad", 3, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}},
               {"velocity_inertial", "m/s", 3, {1, 2, 3, 4, 5, 6}},
               {"rotor_speed", "rad/s", 4, {1, 2, 3, 4, 5, 6, 7, 8}}};
  return t;
}

TEST(Trajectory, ColumnNamesSayWhatEachColumnIs) {
  const auto t = two_rows();
  EXPECT_TRUE(column_names(*t.find("t")).empty());
  EXPECT_EQ(column_names(*t.find("euler")), (std::vector<std::string>{"roll", "pitch", "yaw"}));
  EXPECT_EQ(column_names(*t.find("velocity_inertial")), (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(column_names(*t.find("rotor_speed")), (std::vector<std::string>{"1", "2", "3", "4"}));
}

TEST(Trajectory, CsvHeaderNamesAnglesRollPitchYaw) {
  const auto p = scratch("traj.csv");
  write_csv(p, two_rows());
  std::ifstream in(p);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header,
            "t[s],euler_roll[rad],euler_pitch[rad],euler_yaw[rad],velocity_inertial_x[m/s],"
            "velocity_inertial_y[m/s],velocity_inertial_z[m/s],rotor_speed_1[rad/s],"
            "rotor_speed_2[rad/s],rotor_speed_3[rad/s],rotor_speed_4[rad/s]");
  EXPECT_EQ(row, "0,0.10000000000000001,0.20000000000000001,0.29999999999999999,1,2,3,1,2,3,4");
}

TEST(Trajectory, Hdf5DatasetsCarryUnitsAndColumnNames) {
  const auto p = scratch("traj.h5");
  const auto t = two_rows();
  {
    h5::Handle f = h5::create_file(p);
    write_trajectories(f, 3, std::span<const Trajectory>(&t, 1), h5::Storage{});
  }
  h5::Handle f = h5::open_file(p, false);
  h5::Handle d = h5::open_dataset(f, "sample_3/full/euler");
  EXPECT_EQ(h5::attr_string(d, "units"), "rad");
  EXPECT_EQ(h5::attr_strings(d, "columns"), (std::vector<std::string>{"roll", "pitch", "yaw"}));
  const auto back = read_trajectories(f, 3);
  ASSERT_EQ(back.size(), 1u);
  ASSERT_NE(back[0].find("velocity_inertial"), nullptr);
  EXPECT_EQ(back[0].find("velocity_inertial")->data, t.find("velocity_inertial")->data);
}

}  // namespace
}  // namespace quadmc::io
