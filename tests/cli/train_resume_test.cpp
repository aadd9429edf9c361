// `prime train` killed with SIGKILL in the middle of an epoch resumes from its last
// checkpoint (--resume) and ends with exactly the weights of an uninterrupted run with the
// same seed; a damaged checkpoint stops the run with an error naming the file. A tiny
// network on the committed synthetic scenes, two epochs: seconds.
#include "cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using prime::testing::run_prime;
using prime::testing::scratch_dir;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";

// Every moving vehicle every 8 s (about eighty training samples), one sample per forward
// pass, so the progress bar writes a line per sample.
std::vector<std::string> train_args(const fs::path& out) {
  return {"train", "--data", kSamples, "--out", out.string(), "--epochs", "2", "--resume", "--threads", "1",
          "--param", "sample.official_targets=0", "--param", "sample.stride_s=8",
          "--param", "model.hidden=16", "--param", "model.conv_channels=8", "--param", "model.mlp_hidden=32",
          "--param", "train.max_candidates=16", "--param", "train.keep_nearest=4",
          "--param", "train.batch=4", "--param", "train.micro_batch=1",
          // The last epoch's weights, whatever validation says (train.keep_best is tested below).
          "--param", "train.keep_best=0"};
}

std::string joined(const std::vector<std::string>& args) {
  std::string out;
  for (const auto& a : args) out += " '" + a + "'";
  return out;
}

// The header line of a model or checkpoint file.
std::string header_of(const fs::path& file) {
  const std::string bytes = prime::testing::read_file(file);
  const auto first = bytes.find('\n');
  return bytes.substr(first + 1, bytes.find('\n', first + 1) - first - 1);
}

std::string field(const std::string& header, const std::string& name) {
  const auto at = header.find("\"" + name + "\":");
  if (at == std::string::npos) return "";
  const auto from = at + name.size() + 3;
  return header.substr(from, header.find_first_of(",}", from) - from);
}

TEST(PrimeTrainResume, AfterSigkillMidEpochTheResumedRunEndsWithTheUninterruptedRunsWeights) {
  const fs::path dir = scratch_dir("train_resume_sigkill");
  fs::create_directories(dir / "whole");
  fs::create_directories(dir / "killed");
  const fs::path whole = dir / "whole" / "m.pt", killed = dir / "killed" / "m.pt";
  const auto uninterrupted = run_prime(joined(train_args(whole)) + " --quiet");
  ASSERT_EQ(uninterrupted.status, 0) << uninterrupted.err;

  // The second run's stderr goes into a pipe of one page; once the test stops reading it,
  // the run blocks on its next progress line. Stopping right after the first line of epoch
  // 2 (epoch 1 is checkpointed by then) therefore leaves the run inside epoch 2 when the
  // SIGKILL comes, whatever the machine's speed.
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  fcntl(pipe_fd[1], F_SETPIPE_SZ, 4096);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  std::vector<std::string> args = train_args(killed);
  args.insert(args.begin(), PRIME_EXE);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, PRIME_EXE, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fd[1]);
  std::string err;
  char buf[256];
  while (err.find("epoch 2/2 [") == std::string::npos) {
    const ssize_t n = read(pipe_fd[0], buf, sizeof buf);
    if (n <= 0) break;
    err.append(buf, static_cast<std::size_t>(n));
  }
  ASSERT_NE(err.find("epoch 2/2 ["), std::string::npos) << err;
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  close(pipe_fd[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the run ended on its own: " << status;
  // Killed inside epoch 2: the checkpoint holds epoch 1, and no temporary file is mistaken for it.
  EXPECT_EQ(field(header_of(fs::path(killed.string() + ".checkpoint")), "epochs_done"), "1");
  EXPECT_NE(field(header_of(whole), "payload_fnv1a"), field(header_of(killed), "payload_fnv1a"));

  const auto resumed = run_prime(joined(train_args(killed)) + " --quiet");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resumed from"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("after epoch 1"), std::string::npos) << resumed.err;
  // The same weights, byte for byte (the payload checksum), as the uninterrupted run.
  const std::string weights = field(header_of(whole), "payload_fnv1a");
  ASSERT_FALSE(weights.empty());
  EXPECT_EQ(field(header_of(killed), "payload_fnv1a"), weights);
}

TEST(PrimeTrainResume, ADamagedCheckpointStopsTheRunNamingTheFile) {
  const fs::path dir = scratch_dir("train_resume_damaged");
  const fs::path out = dir / "m.pt";
  const fs::path checkpoint = out.string() + ".checkpoint";
  std::vector<std::string> args = train_args(out);
  args[6] = "1";  // --epochs 1
  ASSERT_EQ(run_prime(joined(args) + " --quiet").status, 0);
  std::string bytes = prime::testing::read_file(checkpoint);
  prime::testing::write_file(checkpoint, bytes.substr(0, bytes.size() / 2));
  args[6] = "2";
  const auto truncated = run_prime(joined(args) + " --quiet");
  EXPECT_NE(truncated.status, 0);
  EXPECT_NE(truncated.err.find(checkpoint.string()), std::string::npos) << truncated.err;
  EXPECT_NE(truncated.err.find("truncated"), std::string::npos) << truncated.err;

  bytes[bytes.size() - 10] ^= 0x5a;
  prime::testing::write_file(checkpoint, bytes);
  const auto flipped = run_prime(joined(args) + " --quiet");
  EXPECT_NE(flipped.status, 0);
  EXPECT_NE(flipped.err.find("damaged"), std::string::npos) << flipped.err;
}

}  // namespace

// train.keep_best: the model file holds the validated epoch with the lowest validation minFDE6;
// off, the last epoch's. A learning rate high enough that validation wanders from epoch to
// epoch, three epochs, every one validated.
TEST(PrimeTrainModelChoice, TheModelFileHoldsTheEpochWithTheLowestValidationMinFde6) {
  const fs::path dir = scratch_dir("train_keep_best");
  for (const bool keep_best : {true, false}) {
    const fs::path out = dir / (keep_best ? "best" : "last") / "m.pt";
    fs::create_directories(out.parent_path());
    std::vector<std::string> args = train_args(out);
    args[6] = "3";          // --epochs 3
    args.back() = std::string("train.keep_best=") + (keep_best ? "1" : "0");
    // With this seed and rate, the K picked by greedy NMS and the architecture of the first
    // shipped models (per-step norm, no candidate summary), the first epoch validates best
    // (minFDE6 1 < 2 < 3), so the two choices differ.
    args.insert(args.end(), {"--param", "train.learning_rate=0.05", "--param", "predict.cover_mass=0", "--param",
                             "model.candidate_summary=0", "--param", "model.step_norm=1"});
    const auto run = run_prime(joined(args) + " --quiet");
    ASSERT_EQ(run.status, 0) << run.err;
    const auto log = nlohmann::json::parse(prime::testing::read_file(out.parent_path() / "training_log.json"));
    std::size_t best_epoch = 0;
    double best_fde = 0.0;
    for (const auto& e : log["epochs"]) {  // the committed samples are synthetic scenes
      ASSERT_TRUE(e.contains("val_synthetic") && e["val_synthetic"].contains("minFDE6")) << e.dump();
      const double fde = e["val_synthetic"]["minFDE6"].get<double>();
      if (best_epoch == 0 || fde < best_fde) {
        best_epoch = e["epoch"].get<std::size_t>();
        best_fde = fde;
      }
    }
    if (keep_best) EXPECT_NE(best_epoch, 3u) << "the last epoch validated best: the test cannot tell the choices apart";
    // The curves beside the log: one minFDE6 marker per validated epoch, with its value, the
    // run named by its model file (m.pt).
    const std::string svg = prime::testing::read_file(out.parent_path() / "training_log.svg");
    for (const auto& e : log["epochs"]) {
      char value[32];
      std::snprintf(value, sizeof value, "%.4g", e["val_synthetic"]["minFDE6"].get<double>());
      const std::string marker = "data-category=\"" + e["epoch"].dump() + "\" data-series=\"m\" data-value=\"" + value + "\"";
      EXPECT_NE(svg.find(marker), std::string::npos) << marker;
    }
    const std::size_t expected = keep_best ? best_epoch : 3;
    EXPECT_EQ(log["model_epoch"].get<std::size_t>(), expected) << log["epochs"].dump();
    // The model file says which epoch it is, and the checkpoint still holds the last one.
    EXPECT_NE(header_of(out).find("\"epochs_done\":" + std::to_string(expected) + ","), std::string::npos) << header_of(out);
    EXPECT_EQ(field(header_of(fs::path(out.string() + ".checkpoint")), "epochs_done"), "3");
  }
}
