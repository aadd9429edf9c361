#include "distributed_training.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <stdexcept>

namespace prime::cli {

namespace {

int integer_setting(const ParsedArgs& args, const std::string& flag, const char* variable, int fallback) {
  // A flag was typed and range-checked by its declaration; only the variable is text here.
  if (const auto v = args.get_count(flag)) return static_cast<int>(*v);
  std::string text, name;
  if (const char* env = std::getenv(variable); env && *env) {
    text = env;
    name = variable;
  } else {
    return fallback;
  }
  try {
    std::size_t used = 0;
    const int value = std::stoi(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return value;
  } catch (const std::exception&) {
    throw UsageError(name + " expects an integer, got '" + text + "'");
  }
}

bool is_loopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

class GlooRankGroup : public RankGroup {
 public:
  GlooRankGroup(const DistributedConfig& c) : rank_(c.rank), size_(c.world_size) {
    const auto timeout = std::chrono::milliseconds(static_cast<long>(c.timeout_s * 1000.0));
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<std::uint16_t>(c.master_port);
    store_options.isServer = c.rank == 0;
    store_options.numWorkers = static_cast<std::size_t>(c.world_size);
    store_options.waitWorkers = true;
    store_options.timeout = timeout;
    const std::string where = c.master_addr + ":" + std::to_string(c.master_port);
    try {
      store_ = c10::make_intrusive<c10d::TCPStore>(c.master_addr, store_options);
      auto options = c10d::ProcessGroupGloo::Options::create(timeout);
      if (const char* iface = std::getenv("GLOO_SOCKET_IFNAME"); iface && *iface)
        options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(iface));
      else if (is_loopback(c.master_addr))
        options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
      else
        options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
      options->threads = 1;
      group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store_, c.rank, c.world_size, options);
    } catch (const c10::Error& e) {
      throw std::runtime_error("rank " + std::to_string(c.rank) + " of " + std::to_string(c.world_size) +
                               " could not meet the others at " + where + " (MASTER_ADDR:MASTER_PORT): " +
                               std::string(e.what_without_backtrace()).substr(0, 300));
    }
  }
  // The last collective before the store's host (rank 0) goes away: no rank is left
  // talking to a closed store.
  ~GlooRankGroup() override {
    try {
      group_->barrier()->wait();
    } catch (const std::exception& e) {
      std::cerr << "train: rank " << rank_ << ": the closing barrier failed: " << e.what() << "\n";
    }
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(float* values, std::size_t count) override { all_reduce(values, count, torch::kFloat32); }
  void sum(double* values, std::size_t count) override { all_reduce(values, count, torch::kFloat64); }

 private:
  void all_reduce(void* values, std::size_t count, torch::ScalarType type) {
    if (count == 0) return;
    std::vector<at::Tensor> tensors{torch::from_blob(values, {static_cast<std::int64_t>(count)}, type)};
    try {
      group_->allreduce(tensors)->wait();  // ReduceOp::SUM, in place
    } catch (const c10::Error& e) {
      throw std::runtime_error("rank " + std::to_string(rank_) + ": all-reduce failed (another rank stopped?): " +
                               std::string(e.what_without_backtrace()).substr(0, 300));
    }
  }
  int rank_, size_;
  c10::intrusive_ptr<c10d::TCPStore> store_;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
};

}  // namespace

DistributedConfig distributed_config(const ParsedArgs& args) {
  DistributedConfig c;
  c.world_size = integer_setting(args, "world-size", "WORLD_SIZE", 1);
  c.rank = integer_setting(args, "rank", "RANK", 0);
  c.master_port = integer_setting(args, "master-port", "MASTER_PORT", c.master_port);
  if (const auto v = args.get("master-addr")) c.master_addr = *v;
  else if (const char* env = std::getenv("MASTER_ADDR"); env && *env) c.master_addr = env;
  if (const auto v = args.get_number("dist-timeout")) c.timeout_s = *v;
  if (c.world_size < 1) throw UsageError("WORLD_SIZE / --world-size expects at least 1, got " + std::to_string(c.world_size));
  if (c.rank < 0 || c.rank >= c.world_size)
    throw UsageError("RANK / --rank " + std::to_string(c.rank) + ": outside [0, " + std::to_string(c.world_size) +
                     ") for a world of " + std::to_string(c.world_size));
  if (c.master_port < 1 || c.master_port > 65535)
    throw UsageError("MASTER_PORT / --master-port " + std::to_string(c.master_port) + ": outside [1, 65535]");
  return c;
}

std::unique_ptr<RankGroup> connect_ranks(const DistributedConfig& config) {
  return std::make_unique<GlooRankGroup>(config);
}

}  // namespace prime::cli
