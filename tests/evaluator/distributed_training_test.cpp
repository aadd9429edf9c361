// Data-parallel `prime train` on torch.distributed's Gloo engine: two ranks on one machine
// (two processes of one torch thread each, the rendezvous store on a free loopback port,
// configured through torchrun's variables RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT) end
// with the weights of one rank trained with the same global batch. A tiny network on the
// committed synthetic scenes: seconds.
//
// Tolerance: each rank runs exactly the micro-batches one rank would (they are dealt out in
// turn), so the only difference is the order in which float gradients are summed; with one
// micro-batch per rank per step that sum is a + b either way. We allow 1e-5 of the largest
// weight, far below what one optimizer step moves (checked below: training moved the
// weights by more than 100 times the tolerance).
#include "evaluator/model_file.h"
#include "evaluator/torch_evaluator_impl.h"

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";

// A port the kernel just handed out on loopback (closed again for the store to take).
int free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return -1;
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

// About eighty samples, global batch 4 in micro-batches of 2: with two ranks, one
// micro-batch per rank per step.
std::vector<std::string> train_args(const fs::path& out) {
  return {PRIME_EXE, "train", "--data", kSamples, "--out", out.string(), "--epochs", "1", "--threads", "1", "--quiet",
          "--dist-timeout", "120",
          "--param", "sample.official_targets=0", "--param", "sample.stride_s=8",
          "--param", "model.hidden=16", "--param", "model.conv_channels=8", "--param", "model.mlp_hidden=32",
          "--param", "train.max_candidates=16", "--param", "train.keep_nearest=4",
          "--param", "train.batch=4", "--param", "train.micro_batch=2"};
}

// Starts `args` with extra environment variables; stderr goes to err_file.
pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& extra_env, const fs::path& err_file) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string v = *e;
    bool replaced = false;
    for (const auto& x : extra_env) replaced = replaced || v.rfind(x.substr(0, x.find('=') + 1), 0) == 0;
    if (!replaced) env.push_back(v);
  }
  env.insert(env.end(), extra_env.begin(), extra_env.end());
  std::vector<char*> envp, argv;
  for (auto& v : env) envp.push_back(v.data());
  envp.push_back(nullptr);
  std::vector<std::string> a = args;
  for (auto& v : a) argv.push_back(v.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, PRIME_EXE, &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The network of a model file, loaded the way Evaluator::load does.
std::vector<torch::Tensor> weights_of(const fs::path& file) {
  const prime::ModelContainer c = prime::read_model_container(file.string(), "PRIME-EVALUATOR-MODEL 1");
  const nlohmann::json header = nlohmann::json::parse(c.header_json);
  const prime::ModelSettings settings = prime::evaluator_detail::settings_from_json(header["model"].dump(), file.string());
  prime::net::PrimeNet net(settings);
  prime::evaluator_detail::deserialize_module(*net, c.payload, file.string());
  std::vector<torch::Tensor> out;
  for (const auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

double max_abs(const std::vector<torch::Tensor>& a) {
  double m = 0;
  for (const auto& t : a) m = std::max(m, t.abs().max().item<double>());
  return m;
}

double max_difference(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, (a[i] - b[i]).abs().max().item<double>());
  return m;
}

TEST(DistributedTraining, TwoGlooRanksEndWithTheWeightsOfOneRankWithTheSameGlobalBatch) {
  const fs::path dir = prime::testing::scratch_dir("distributed_training");
  fs::create_directories(dir / "one");
  fs::create_directories(dir / "two");
  const fs::path one = dir / "one" / "m.pt", two = dir / "two" / "m.pt";

  const pid_t single = spawn(train_args(one), {"WORLD_SIZE=1", "RANK=0"}, dir / "one.err");
  ASSERT_GT(single, 0);
  ASSERT_EQ(wait_exit(single), 0) << prime::testing::read_file(dir / "one.err");

  const int port = free_loopback_port();
  ASSERT_GT(port, 0);
  const std::vector<std::string> common = {"WORLD_SIZE=2", "MASTER_ADDR=127.0.0.1", "MASTER_PORT=" + std::to_string(port)};
  std::vector<std::string> env0 = common, env1 = common;
  env0.push_back("RANK=0");
  env1.push_back("RANK=1");
  const pid_t rank0 = spawn(train_args(two), env0, dir / "rank0.err");
  const pid_t rank1 = spawn(train_args(two), env1, dir / "rank1.err");
  ASSERT_GT(rank0, 0);
  ASSERT_GT(rank1, 0);
  const int status1 = wait_exit(rank1), status0 = wait_exit(rank0);
  ASSERT_EQ(status0, 0) << prime::testing::read_file(dir / "rank0.err");
  ASSERT_EQ(status1, 0) << prime::testing::read_file(dir / "rank1.err");
  EXPECT_NE(prime::testing::read_file(dir / "rank1.err").find("rank 1 of 2"), std::string::npos);

  // Rank 0 wrote the model and the log; the log records the two ranks.
  const nlohmann::json log = nlohmann::json::parse(prime::testing::read_file(dir / "two" / "training_log.json"));
  EXPECT_EQ(log["ranks"], 2);
  const nlohmann::json log_one = nlohmann::json::parse(prime::testing::read_file(dir / "one" / "training_log.json"));
  EXPECT_EQ(log["epochs"][0]["train_samples"], log_one["epochs"][0]["train_samples"]);

  const auto w1 = weights_of(one), w2 = weights_of(two);
  const double tolerance = 1e-5 * max_abs(w1);
  EXPECT_LE(max_difference(w1, w2), tolerance);
  // The weights the run started from (the seeded initialisation of train.seed = 1): the
  // comparison above is far finer than what training changed.
  const nlohmann::json header = nlohmann::json::parse(prime::read_model_container(one.string(), "PRIME-EVALUATOR-MODEL 1").header_json);
  prime::net::PrimeNet initial(prime::evaluator_detail::settings_from_json(header["model"].dump(), one.string()));
  prime::net::initialise(initial, 1);
  std::vector<torch::Tensor> w0;
  for (const auto& p : initial->parameters()) w0.push_back(p.detach());
  EXPECT_GT(max_difference(w0, w1), 100 * tolerance);
  // Validation was sharded too and summed back: both runs report the same numbers.
  EXPECT_NEAR(log["epochs"][0]["val_loss"].get<double>(), log_one["epochs"][0]["val_loss"].get<double>(), 1e-6);
}

TEST(DistributedTraining, ARankOutsideTheWorldIsRefusedNamingTheVariable) {
  const fs::path dir = prime::testing::scratch_dir("distributed_training_bad_rank");
  const pid_t pid = spawn(train_args(dir / "m.pt"), {"WORLD_SIZE=2", "RANK=2"}, dir / "err");
  ASSERT_GT(pid, 0);
  EXPECT_NE(wait_exit(pid), 0);
  const std::string err = prime::testing::read_file(dir / "err");
  EXPECT_NE(err.find("RANK"), std::string::npos) << err;
  EXPECT_NE(err.find("outside [0, 2)"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "m.pt"));
}

}  // namespace
