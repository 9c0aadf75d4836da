#include <cstdlib>
#include <filesystem>

#include "sim_test_support.hpp"
#include <gtest/gtest.h>
#include <unistd.h>

#include "binpick/recording/recording.hpp"
#include "binpick/sim/world.hpp"
#include "binpick/sim/world_file.hpp"

namespace {

namespace fs = std::filesystem;

int run(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()); }

TEST(BinpickSim, ASequenceEmptiesTheBinAndReplays) {
  const fs::path out = fs::temp_directory_path() / ("binpick_sim_tool_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string tool = std::string(BINPICK_BIN_DIR) + "/binpick-sim";
  ASSERT_EQ(run(tool + " --scene stacked --boxes 3 --seed 6 --sequence --out " + out.string()), 0);
  const binpick::recording::RecordingReader reader(out);
  ASSERT_GE(reader.frame_names().size(), 2u);
  const auto first = reader.read_frame(reader.frame_names().front());
  const auto last = reader.read_frame(reader.frame_names().back());
  ASSERT_TRUE(first.truth && last.truth);
  EXPECT_EQ(first.truth->boxes.size() + 1, reader.frame_names().size());
  EXPECT_TRUE(last.truth->boxes.empty());
  EXPECT_EQ(first.notes.at("scene"), "stacked");
  // A second run into the same folder is refused rather than mixing two recordings.
  EXPECT_NE(run(tool + " --scene single --out " + out.string()), 0);
  EXPECT_NE(run(tool + " --scene nonsense --out " + out.string() + "-x"), 0);
  fs::remove_all(out);
}

TEST(BinpickSim, RendersASavedBinAsTheDaemonLeftIt) {
  const fs::path dir = fs::temp_directory_path() / ("binpick_sim_world_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const binpick::sim::SimOptions options = binpick::sim::testing::scene("cluttered", 5, 4);
  const binpick::sim::World original(options);
  // Keep two of its boxes, as if the others had been picked.
  std::vector<binpick::sim::Box> kept;
  for (const auto& box : original.boxes()) {
    if (box.rests_on.empty() && kept.size() < 2) kept.push_back(box);
  }
  ASSERT_EQ(kept.size(), 2u);
  for (auto& box : kept) box.rests_on.clear();
  const fs::path file = dir / "virtual_world.json";
  binpick::sim::save_world_boxes(file, kept);
  const std::string tool = std::string(BINPICK_BIN_DIR) + "/binpick-sim";
  ASSERT_EQ(run(tool + " --world " + file.string() + " --out " + (dir / "rec").string()), 0);
  const binpick::recording::RecordingReader reader(dir / "rec");
  ASSERT_EQ(reader.frame_names().size(), 1u);
  const auto frame = reader.read_frame(reader.frame_names().front());
  ASSERT_TRUE(frame.truth);
  ASSERT_EQ(frame.truth->boxes.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(frame.truth->boxes[k].id, kept[k].id);
    EXPECT_NEAR(frame.truth->boxes[k].size.x(), kept[k].size.x(), 1e-9);
  }
  // A file that is not there is an error, not an empty bin.
  EXPECT_NE(run(tool + " --world " + (dir / "missing.json").string() + " --out " + (dir / "rec2").string()), 0);
  EXPECT_FALSE(fs::exists(dir / "rec2" / "frames"));
  fs::remove_all(dir);
}

}  // namespace
