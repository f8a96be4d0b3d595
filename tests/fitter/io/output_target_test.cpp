// Where atomic writes land (fitter/src/internal/output_target.h), through the public
// writers: a symbolic link is written through, nodes that are not regular
// files are refused and left as they are, and nothing temporary is left.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "hshfit/csv_table.h"
#include "hshfit/measurement_file.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

namespace fs = std::filesystem;
using testing::ExpectError;
using testing::ScratchDir;

TEST(OutputTarget, BadInputLinkWrittenThroughNodesRefused) {
  ScratchDir dir;
  const Measurements m = testing::SmallMeasurements(5, 1, 0, 2);
  // Through a chain of links: the final target is replaced, the links stay.
  fs::create_directory(dir / "store");
  testing::WriteBytes(dir / "store/real.h5", "old");
  fs::create_symlink(dir / "store/real.h5", dir / "a.h5");
  fs::create_symlink(dir / "a.h5", dir / "b.h5");
  WriteMeasurements(dir / "b.h5", m);
  EXPECT_TRUE(fs::is_symlink(dir / "b.h5"));
  EXPECT_TRUE(fs::is_symlink(dir / "a.h5"));
  EXPECT_NO_FATAL_FAILURE(testing::ExpectSameMeasurements(ReadMeasurements(dir / "store/real.h5"), m));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "store"), fs::directory_iterator()), 1);
  WriteFileAtomically(dir / "b.h5", "text");
  EXPECT_EQ(testing::ReadBytes(dir / "store/real.h5"), "text");
  EXPECT_TRUE(fs::is_symlink(dir / "b.h5"));

  // Refused, and the node is left as it was.
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  ExpectError([&] { WriteMeasurements(dir / "fifo", m); }, {dir / "fifo", "is a FIFO, not a regular file"});
  ExpectError([&] { WriteFileAtomically(dir / "fifo", "x"); }, {dir / "fifo", "is a FIFO"});
  EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
  fs::create_directory(dir / "d.h5");
  ExpectError([&] { WriteMeasurements(dir / "d.h5", m); }, {dir / "d.h5", "is a directory"});
  EXPECT_TRUE(fs::is_directory(dir / "d.h5"));
  fs::create_symlink(dir / "nowhere", dir / "dangling.h5");
  ExpectError([&] { WriteMeasurements(dir / "dangling.h5", m); }, {dir / "dangling.h5", "does not exist"});
  EXPECT_FALSE(fs::exists(dir / "nowhere"));
  ExpectError([&] { WriteFileAtomically("/dev/null", "x"); }, {"/dev/null", "is a character device"});
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  // store, a.h5, b.h5, fifo, d.h5, dangling.h5: no temporary left.
  EXPECT_EQ(dir.Entries(), 6);
}

}  // namespace
}  // namespace hshfit
