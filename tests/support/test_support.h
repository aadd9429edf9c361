#pragma once
// Shared helpers for tests: where the recorded data lives and scratch folders.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

namespace prime::testing {

// ../shared/data next to the project (or $PRIME_SHARED_DATA), if present.
std::optional<std::filesystem::path> shared_data_dir();

// A fresh empty folder under the build tree, removed and recreated on each call.
std::filesystem::path scratch_dir(const std::string& name);

void write_file(const std::filesystem::path& path, const std::string& text);
std::string read_file(const std::filesystem::path& path);

}  // namespace prime::testing

// Skips the current test, saying why, when the recorded data set is absent (a user's
// checkout has no ../shared).
#define PRIME_REQUIRE_SHARED_DATA(var)                                                   \
  const auto var##_opt = ::prime::testing::shared_data_dir();                             \
  if (!var##_opt) GTEST_SKIP() << "../shared/data not found (set PRIME_SHARED_DATA): "     \
                                  "this test needs the recorded Argoverse 2 / NGSIM scenes"; \
  const std::filesystem::path var = *var##_opt
