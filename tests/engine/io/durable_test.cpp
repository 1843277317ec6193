// durable.cpp: renames and removals that survive a crash, and the output lock that keeps two
// runs off one file (the end-to-end kills are in tests/engine/runner/durability_test.cpp).
#include "quadmc/io/durable.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <string>

#include "results_fixture.hpp"

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;
using fixture::scratch;

std::string contents(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Durable, RenameReplacesTheTargetWithTheSourcesBytes) {
  const fs::path from = scratch("durable_from"), to = scratch("durable_to");
  std::ofstream(from) << "new";
  std::ofstream(to) << "old";
  durable_rename(from, to);
  EXPECT_FALSE(fs::exists(from));
  EXPECT_EQ(contents(to), "new");
  try {
    durable_rename(from, to);  // the source is gone
    FAIL() << "renaming a missing file must throw";
  } catch (const IoError& e) {
    EXPECT_EQ(e.errnum, ENOENT);
    EXPECT_NE(std::string(e.what()).find(from.string()), std::string::npos) << e.what();
  }
}

TEST(Durable, RemoveTakesAWholeTreeAndAMissingPathIsNoError) {
  const fs::path dir = scratch("durable_tree");
  fs::create_directories(dir / "a" / "b");
  std::ofstream(dir / "a" / "b" / "f") << "x";
  std::ofstream(dir / "g") << "y";
  durable_remove(dir);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_NO_THROW(durable_remove(dir));
  const fs::path file = scratch("durable_file");
  std::ofstream(file) << "z";
  durable_remove(file);
  EXPECT_FALSE(fs::exists(file));
  // A dangling symbolic link is removed too (its target never existed).
  const fs::path link = scratch("durable_link");
  fs::create_symlink(scratch("durable_nowhere"), link);
  durable_remove(link);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
}

TEST(OutputLock, ASecondLockOnTheSameOutputIsRefusedAndNamesTheHolder) {
  const fs::path target = scratch("locked.h5");
  const fs::path lock_file = OutputLock::lock_path(target);
  EXPECT_EQ(lock_file, fs::path(target.string() + ".lock"));
  EXPECT_EQ(OutputLock::holder(target), "");  // nobody holds it
  {
    const OutputLock lock(target);
    ASSERT_TRUE(fs::exists(lock_file));
    const std::string who = OutputLock::holder(target);
    EXPECT_EQ(who.rfind("pid " + std::to_string(::getpid()) + " on host ", 0), 0u) << who;
    EXPECT_NE(who.find(" since 20"), std::string::npos) << who;
    try {
      const OutputLock second(target);  // another open file description: flock refuses it
      FAIL() << "a second lock must be refused";
    } catch (const LockHeld& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(target.string() + " is being written by another quadmc run (" + who),
                std::string::npos)
          << what;
    }
  }
  // Released: the lock file is gone and the output can be locked again.
  EXPECT_FALSE(fs::exists(lock_file));
  EXPECT_EQ(OutputLock::holder(target), "");
  EXPECT_NO_THROW(OutputLock{target});
}

TEST(OutputLock, AStaleLockFileNobodyHoldsIsTakenOver) {
  const fs::path target = scratch("stale.h5");
  std::ofstream(OutputLock::lock_path(target)) << "pid 1 on host gone since 2000-01-01T00:00:00Z\n";
  EXPECT_EQ(OutputLock::holder(target), "");  // a file, but no flock on it
  const OutputLock lock(target);
  EXPECT_NE(OutputLock::holder(target).find(std::to_string(::getpid())), std::string::npos);
}

TEST(OutputLock, AMovedLockKeepsTheOutputLocked) {
  const fs::path target = scratch("moved.h5");
  OutputLock a(target);
  {
    OutputLock b(std::move(a));  // a no longer owns it: its destructor must not unlock
  }
  EXPECT_FALSE(fs::exists(OutputLock::lock_path(target)));
  EXPECT_NO_THROW(OutputLock{target});
}

}  // namespace
}  // namespace quadmc::io
