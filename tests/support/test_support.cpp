#include "support/test_support.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace prime::testing {

std::optional<std::filesystem::path> shared_data_dir() {
  if (const char* env = std::getenv("PRIME_SHARED_DATA"); env && *env) {
    if (std::filesystem::is_directory(env)) return std::filesystem::path(env);
    return std::nullopt;
  }
  const auto candidate = std::filesystem::path(PRIME_SOURCE_DIR) / ".." / "shared" / "data";
  if (std::filesystem::is_directory(candidate)) return std::filesystem::weakly_canonical(candidate);
  return std::nullopt;
}

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(PRIME_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace prime::testing
