// Dataset folders linked into place: symbolic links to folders are followed everywhere,
// and a link cycle is reported once instead of being walked forever.
#include "io/dataset.h"

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

namespace prime::io {
namespace {

namespace fs = std::filesystem;

std::set<std::string> ids(const DatasetIndex& index) {
  std::set<std::string> out;
  for (const auto& e : index.scenes) out.insert(e.id);
  return out;
}

TEST(DatasetLinks, LinkedAv2AndCommonRoadFoldersAreFollowedAndACycleReportedOnce) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const fs::path root = prime::testing::scratch_dir("dataset_links");
  fs::create_directories(root / "commonroad");
  fs::create_directory_symlink(fs::absolute(data / "av2"), root / "av2");
  fs::create_directory_symlink(fs::absolute(data / "commonroad" / "ngsim"), root / "commonroad" / "ngsim");
  fs::create_directory_symlink(fs::absolute(root), root / "commonroad" / "loop");  // back to the root

  const DatasetIndex linked = index_dataset(root.string());
  std::set<std::string> expected = ids(index_dataset((data / "av2").string()));
  const std::set<std::string> ngsim = ids(index_dataset((data / "commonroad" / "ngsim").string()));
  ASSERT_FALSE(expected.empty());
  ASSERT_FALSE(ngsim.empty());
  expected.insert(ngsim.begin(), ngsim.end());
  EXPECT_EQ(ids(linked), expected);
  EXPECT_EQ(linked.scenes.size(), expected.size());  // nothing indexed twice through the loop

  std::size_t cycles = 0;
  for (const std::string& e : linked.errors) cycles += e.find("symbolic-link cycle") != std::string::npos;
  EXPECT_EQ(cycles, 1u);

  // The linked scenes load from their link paths.
  for (const auto& e : linked.scenes)
    if (e.format == SourceFormat::Av2Forecasting) EXPECT_NO_THROW(load_scene(e)) << e.id;

  // A root that is itself a link works the same.
  const fs::path link_root = prime::testing::scratch_dir("dataset_link_root") / "data";
  fs::create_directory_symlink(root, link_root);
  EXPECT_EQ(ids(index_dataset(link_root.string())), expected);
}

}  // namespace
}  // namespace prime::io
