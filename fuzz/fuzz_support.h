#pragma once
// What every harness in fuzz/ shares. A harness is one file, NAME_fuzz.cpp, defining
// LLVMFuzzerTestOneInput: it feeds the bytes to one reader and catches only that reader's
// documented error (a ReadError naming the file it was given, an ApiError with a 4xx
// status...). Anything else (another exception, a crash, a sanitizer report, a leak) is a
// finding. Its seeds are named by "// fuzz-seeds:" lines that
// fuzz/make_seeds.py reads (README, Reliability).
#include "io/read_error.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

namespace prime::fuzz {

inline std::string bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A folder of this process's own under the temporary directory (tmpfs where there is one)
// for readers that only take a path; removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("prime-fuzz-" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(d);
    static struct Cleanup {
      std::filesystem::path p;
      ~Cleanup() {
        std::error_code e;
        std::filesystem::remove_all(p, e);
      }
    } cleanup{d};
    return d;
  }();
  return dir;
}

// Writes the bytes to scratch_dir()/relative (folders created) and returns its path.
inline std::string write_scratch(const std::string& relative, std::string_view content) {
  const std::filesystem::path p = scratch_dir() / relative;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", p.c_str());
    std::abort();
  }
  return p.string();
}

// A reader's error must name the file it was asked to read (or a file inside that folder).
inline void expect_names(const io::ReadError& e, const std::string& path) {
  if (e.file().rfind(path, 0) != 0) {
    std::fprintf(stderr, "ReadError names '%s', expected '%s': %s\n", e.file().c_str(), path.c_str(), e.what());
    std::abort();
  }
}

}  // namespace prime::fuzz
