// Rotated backups on real SQLite files: the timestamped name and its strict pattern, the newest N
// kept, files that are not the rotation's left alone, and a failed copy that deletes nothing.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "store/backup_rotation.hpp"
#include "store/store.hpp"

namespace uvdose::store {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t k2026_12_24T06_24_00Z = 1798093440;

class BackupRotationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_rotation_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "backups");
    auto s = Store::open((dir_ / "uvdose.db").string());
    ASSERT_TRUE(s) << s.message();
    store_.emplace(std::move(*s));
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(dir_);
  }
  std::string backups() const { return (dir_ / "backups").string(); }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir_ / "backups")) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
  }
  fs::path dir_;
  std::optional<Store> store_;
};

TEST(BackupRotationName, IsUtcCompactIso8601AndMatchesOnlyItsOwnPattern) {
  EXPECT_EQ(rotated_backup_name("uvdose", k2026_12_24T06_24_00Z + 5), "uvdose.20261224T062405Z.db");
  EXPECT_EQ(backup_stem("/var/lib/uvdose/uvdose.db"), "uvdose");
  EXPECT_EQ(backup_stem("station"), "station");
  EXPECT_TRUE(is_rotated_backup_name("uvdose.20261224T062405Z.db", "uvdose"));
  for (const char* other : {"uvdose.db", "uvdose.20261224T062405Z.db.partial", "uvdose.20261224T062405Z.db.tmp.1.0",
                            "uvdose.2026122xT062405Z.db", "uvdose.20261224T062405.db", "uvdosex.20261224T062405Z.db",
                            "other.20261224T062405Z.db", "uvdose.20261224T062405Z.sqlite", "uvdose.db.schema-2.bak"})
    EXPECT_FALSE(is_rotated_backup_name(other, "uvdose")) << other;
}

TEST_F(BackupRotationTest, KeepsTheNewestNAndDeletesOlderOnesAfterTheNewCopy) {
  for (int i = 0; i < 4; ++i) {
    auto r = backup_with_rotation(*store_, backups(), 2, k2026_12_24T06_24_00Z + 86400 * i);
    ASSERT_TRUE(r) << r.message();
    EXPECT_TRUE(r->warnings.empty());
    EXPECT_EQ(r->deleted.size(), i < 2 ? 0u : 1u);
  }
  EXPECT_EQ(names(), (std::vector<std::string>{"uvdose.20261226T062400Z.db", "uvdose.20261227T062400Z.db"}));
  auto copy = Store::open((dir_ / "backups" / "uvdose.20261227T062400Z.db").string());
  EXPECT_TRUE(copy) << copy.message();
}

TEST_F(BackupRotationTest, LeavesFilesThatAreNotItsOwnAlone) {
  std::ofstream(dir_ / "backups" / "notes.txt") << "mine";
  std::ofstream(dir_ / "backups" / "uvdose.db") << "a hand-made copy";
  std::ofstream(dir_ / "backups" / "uvdose.20200101T000000Z.db") << "not SQLite";
  fs::create_directory(dir_ / "backups" / "uvdose.20200102T000000Z.db");
  auto r = backup_with_rotation(*store_, backups(), 1, k2026_12_24T06_24_00Z);
  ASSERT_TRUE(r) << r.message();
  EXPECT_TRUE(r->deleted.empty());
  ASSERT_EQ(r->warnings.size(), 2u);
  EXPECT_NE(r->warnings[0].find("uvdose.2020010"), std::string::npos) << r->warnings[0];
  EXPECT_EQ(names().size(), 5u);
}

// A clock that ran ahead left a copy with a later name: the copy just written still stays.
TEST_F(BackupRotationTest, NeverDeletesTheCopyJustWritten) {
  ASSERT_TRUE(backup_with_rotation(*store_, backups(), 1, k2026_12_24T06_24_00Z + 86400 * 365));
  auto r = backup_with_rotation(*store_, backups(), 1, k2026_12_24T06_24_00Z);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(names(), (std::vector<std::string>{"uvdose.20261224T062400Z.db"}));
}

// The new copy cannot be written (its name is taken, as two runs in one second would): nothing is
// deleted, and the error names the path.
TEST_F(BackupRotationTest, AFailedCopyDeletesNothingAndNamesThePath) {
  ASSERT_TRUE(backup_with_rotation(*store_, backups(), 1, k2026_12_24T06_24_00Z));
  auto r = backup_with_rotation(*store_, backups(), 1, k2026_12_24T06_24_00Z);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("uvdose.20261224T062400Z.db"), std::string::npos) << r.message();
  fs::create_directories(dir_ / "backups" / "uvdose.20261225T062400Z.db.partial" / "blocker");
  EXPECT_FALSE(backup_with_rotation(*store_, backups(), 1, k2026_12_24T06_24_00Z + 86400));
  EXPECT_TRUE(fs::exists(dir_ / "backups" / "uvdose.20261224T062400Z.db"));
  EXPECT_FALSE(fs::exists(dir_ / "backups" / "uvdose.20261225T062400Z.db"));
}

TEST_F(BackupRotationTest, AMissingOrUnwritableDirectoryIsNamed) {
  auto missing = backup_with_rotation(*store_, (dir_ / "nowhere").string(), 3, k2026_12_24T06_24_00Z);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("nowhere"), std::string::npos) << missing.message();
  std::ofstream(dir_ / "plain") << "x";
  auto file = backup_with_rotation(*store_, (dir_ / "plain").string(), 3, k2026_12_24T06_24_00Z);
  ASSERT_FALSE(file);
  EXPECT_NE(file.message().find("not a directory"), std::string::npos) << file.message();
  EXPECT_FALSE(backup_with_rotation(*store_, backups(), 0, k2026_12_24T06_24_00Z));
  // /proc refuses new files even to root (the test runs as root here, so chmod would not do).
  auto read_only = backup_with_rotation(*store_, "/proc", 3, k2026_12_24T06_24_00Z);
  ASSERT_FALSE(read_only);
  EXPECT_NE(read_only.message().find("/proc/uvdose.20261224T062400Z.db"), std::string::npos) << read_only.message();
}

}  // namespace
}  // namespace uvdose::store
