#pragma once
// Data-parallel training on torch.distributed's own engine: a c10d::TCPStore for the
// rendezvous and a c10d::ProcessGroupGloo for the all-reduces (distributed_training_torch.cpp;
// this header stays torch-free). A worker is configured the way torchrun configures one:
// MASTER_ADDR, MASTER_PORT, RANK and WORLD_SIZE in the environment, or the flags
// --master-addr, --master-port, --rank, --world-size (a flag wins over its variable), so
// `prime train` runs unchanged under torchrun-style launchers, srun or a Kubernetes
// Indexed Job (README).
#include "options.h"
#include "evaluator/trainer.h"

#include <memory>
#include <string>

namespace prime::cli {

struct DistributedConfig {
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;  // torchrun's default
  int rank = 0;
  int world_size = 1;
  double timeout_s = 600.0;  // --dist-timeout: waiting for the other ranks, and for one all-reduce
};

// UsageError naming the flag or variable that is malformed or out of range (rank outside
// [0, world size), port outside [1, 65535]).
DistributedConfig distributed_config(const ParsedArgs& args);

// Meets the other ranks (rank 0 hosts the store on master_port) and opens the Gloo group
// over TCP: on loopback when MASTER_ADDR is a loopback address, on GLOO_SOCKET_IFNAME when
// set, else on the interface this host's name resolves to (as torch.distributed does).
// Throws std::runtime_error naming the address when the ranks cannot meet.
std::unique_ptr<RankGroup> connect_ranks(const DistributedConfig& config);

}  // namespace prime::cli
