#include "feature_cache.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <unistd.h>

namespace prime::cli {

namespace {

namespace fs = std::filesystem;
constexpr const char* kCacheTag = "PRIME-FEATURE-CACHE 1";

struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 0x100000001b3ULL;
    }
  }
  void add(const std::string& s) {
    add(s.data(), s.size());
    add("\0", 1);
  }
  template <class T>
  void add_value(T v) {
    add(&v, sizeof v);
  }
};

// Size and modification time of a file, or of every file below a folder.
void add_file_identity(Fnv& fnv, const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  const auto add_one = [&](const fs::path& p) {
    fnv.add(p.string());
    fnv.add_value(static_cast<std::uint64_t>(fs::file_size(p, ec)));
    fnv.add_value(static_cast<std::int64_t>(fs::last_write_time(p, ec).time_since_epoch().count()));
  };
  if (fs::is_directory(path, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(path, fs::directory_options::follow_directory_symlink, ec))
      if (e.is_regular_file(ec)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) add_one(f);
  } else {
    add_one(path);
  }
}

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <class T>
  void value(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const std::string& s) {
    value<std::uint64_t>(s.size());
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(v.size());
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  explicit Reader(std::istream& in) : in_(in) {}
  template <class T>
  T value() {
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!in_) throw std::runtime_error("truncated");
    return v;
  }
  std::string text() {
    const auto n = length();
    std::string s(n, '\0');
    in_.read(s.data(), static_cast<std::streamsize>(n));
    if (!in_) throw std::runtime_error("truncated");
    return s;
  }
  template <class T>
  std::vector<T> array() {
    const auto n = length();
    std::vector<T> v(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in_) throw std::runtime_error("truncated");
    return v;
  }

 private:
  std::size_t length() {
    const auto n = value<std::uint64_t>();
    if (n > (std::uint64_t{1} << 34)) throw std::runtime_error("damaged (an array of " + std::to_string(n) + ")");
    return static_cast<std::size_t>(n);
  }
  std::istream& in_;
};

void write_example(Writer& w, const TrainingExample& ex) {
  w.text(ex.scene_id);
  w.text(ex.target_id);
  w.value<std::uint64_t>(ex.t0);
  w.value<std::uint8_t>(ex.synthetic ? 1 : 0);
  const SampleFeatures& f = ex.features;
  w.value(f.origin.x());
  w.value(f.origin.y());
  w.value(f.heading);
  for (std::size_t n : {f.num_paths, f.num_agents, f.num_candidates, f.history_steps, f.future_steps, f.path_points})
    w.value<std::uint64_t>(n);
  w.array(f.paths);
  w.array(f.tracks);
  w.array(f.futures);
  w.array(f.candidate_path);
  std::vector<std::uint64_t> candidate_index(f.candidate_index.begin(), f.candidate_index.end());
  std::vector<std::uint64_t> path_index(f.path_index.begin(), f.path_index.end());
  w.array(candidate_index);
  w.array(path_index);
  w.value<std::uint64_t>(f.agent_ids.size());
  for (const auto& id : f.agent_ids) w.text(id);
  w.array(ex.distance);
  w.array(ex.truth);
  w.array(ex.truth_valid);
}

TrainingExample read_example(Reader& r) {
  TrainingExample ex;
  ex.scene_id = r.text();
  ex.target_id = r.text();
  ex.t0 = static_cast<std::size_t>(r.value<std::uint64_t>());
  ex.synthetic = r.value<std::uint8_t>() != 0;
  SampleFeatures& f = ex.features;
  const double x = r.value<double>(), y = r.value<double>();
  f.origin = Vec2(x, y);
  f.heading = r.value<double>();
  for (std::size_t* n : {&f.num_paths, &f.num_agents, &f.num_candidates, &f.history_steps, &f.future_steps, &f.path_points})
    *n = static_cast<std::size_t>(r.value<std::uint64_t>());
  f.paths = r.array<float>();
  f.tracks = r.array<float>();
  f.futures = r.array<float>();
  f.candidate_path = r.array<std::int64_t>();
  const auto candidate_index = r.array<std::uint64_t>();
  const auto path_index = r.array<std::uint64_t>();
  f.candidate_index.assign(candidate_index.begin(), candidate_index.end());
  f.path_index.assign(path_index.begin(), path_index.end());
  const auto agents = r.value<std::uint64_t>();
  if (agents > 100000) throw std::runtime_error("damaged (agent count)");
  for (std::uint64_t a = 0; a < agents; ++a) f.agent_ids.push_back(r.text());
  ex.distance = r.array<float>();
  ex.truth = r.array<float>();
  ex.truth_valid = r.array<std::uint8_t>();
  // The arrays must have the shapes the counts say, or the cache is damaged.
  const bool shapes = f.paths.size() == f.num_paths * f.path_points * 2 &&
                      f.tracks.size() == f.num_paths * f.num_agents * f.history_steps * kTrackChannels &&
                      f.futures.size() == f.num_candidates * f.future_steps * kFutureChannels &&
                      f.candidate_path.size() == f.num_candidates && ex.distance.size() == f.num_candidates &&
                      ex.truth.size() == f.future_steps * 2 && ex.truth_valid.size() == f.future_steps;
  if (!shapes) throw std::runtime_error("damaged (array shapes differ from their counts)");
  return ex;
}

}  // namespace

std::size_t example_bytes(const TrainingExample& ex) {
  const SampleFeatures& f = ex.features;
  std::size_t n = sizeof(TrainingExample) + ex.scene_id.capacity() + ex.target_id.capacity();
  n += f.paths.capacity() * sizeof(float) + f.tracks.capacity() * sizeof(float) + f.futures.capacity() * sizeof(float);
  n += f.candidate_path.capacity() * sizeof(std::int64_t) + f.candidate_index.capacity() * sizeof(std::size_t) +
       f.path_index.capacity() * sizeof(std::size_t);
  for (const auto& id : f.agent_ids) n += sizeof(std::string) + id.capacity();
  n += ex.distance.capacity() * sizeof(float) + ex.truth.capacity() * sizeof(float) + ex.truth_valid.capacity();
  return n;
}

std::string feature_cache_key(const std::vector<io::SceneEntry>& scenes, const ParamSet& params,
                              const std::vector<std::string>& ignored_prefixes) {
  Fnv fnv;
  fnv.add(kCacheTag);
  // The code: any rebuild of this executable misses.
  add_file_identity(fnv, fs::read_symlink("/proc/self/exe").string());
  for (const auto& spec : params.specs()) {
    bool ignored = false;
    for (const auto& p : ignored_prefixes) ignored = ignored || spec.name.rfind(p, 0) == 0;
    if (ignored) continue;
    fnv.add(spec.name);
    fnv.add_value(params.get(spec.name));
  }
  for (const auto& s : scenes) {
    fnv.add(s.id);
    fnv.add_value(static_cast<int>(s.format));
    fnv.add_value(s.case_id.value_or(-1));
    add_file_identity(fnv, s.path);
    add_file_identity(fnv, s.map_path);
    add_file_identity(fnv, s.companion_path);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv.h));
  return hex;
}

std::string feature_cache_path(const std::string& dir, const std::string& key) {
  return (fs::path(dir) / ("features-" + key + ".bin")).string();
}

std::optional<CachedPass> read_feature_cache(const std::string& dir, const std::string& key, std::string& why) {
  const std::string path = feature_cache_path(dir, key);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = path + " not found";
    return std::nullopt;
  }
  std::string tag, file_key;
  std::getline(in, tag);
  std::getline(in, file_key);
  if (tag != kCacheTag || file_key != key) {
    why = path + " is not a feature cache of this key";
    return std::nullopt;
  }
  try {
    Reader r(in);
    CachedPass pass;
    const auto counts = r.value<std::uint64_t>();
    if (counts > 1000) throw std::runtime_error("damaged (count entries)");
    for (std::uint64_t i = 0; i < counts; ++i) {
      const std::string name = r.text();
      pass.counts[name] = static_cast<std::size_t>(r.value<std::uint64_t>());
    }
    const auto n = r.value<std::uint64_t>();
    if (n > 100000000) throw std::runtime_error("damaged (example count)");
    pass.examples.reserve(static_cast<std::size_t>(n));
    for (std::uint64_t i = 0; i < n; ++i) pass.examples.push_back(read_example(r));
    if (r.value<std::uint64_t>() != n) throw std::runtime_error("damaged (end mark)");
    return pass;
  } catch (const std::exception& e) {
    why = path + ": " + e.what();
    return std::nullopt;
  }
}

void write_feature_cache(const std::string& dir, const std::string& key, const CachedPass& pass) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string path = feature_cache_path(dir, key), temporary = path + ".partial." + std::to_string(getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write the feature cache " + temporary);
    out << kCacheTag << "\n" << key << "\n";
    Writer w(out);
    w.value<std::uint64_t>(pass.counts.size());
    for (const auto& [name, n] : pass.counts) {
      w.text(name);
      w.value<std::uint64_t>(n);
    }
    w.value<std::uint64_t>(pass.examples.size());
    for (const auto& ex : pass.examples) write_example(w, ex);
    w.value<std::uint64_t>(pass.examples.size());
    if (!out) throw std::runtime_error("cannot write the feature cache " + temporary);
  }
  fs::rename(temporary, path, ec);
  if (ec) throw std::runtime_error("cannot write the feature cache " + path + ": " + ec.message());
}

}  // namespace prime::cli
