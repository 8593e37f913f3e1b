#pragma once
/// @file Data-parallel training over processes on libtorch's own distributed
/// engine (c10d): a ProcessGroupGloo on the CPU, joined through a c10d
/// TCPStore or FileStore, in the style of torchrun (docs/training.md).
///
/// Every rank runs the same trainer on its slice of each global batch; the
/// trainer sums the ranks' loss-weighted gradients here and divides by the
/// summed weight, so the step is the one a single process takes on the whole
/// batch (up to float rounding). A collective that fails (a rank died, or none
/// answered within the timeout) throws DistributedError naming the lost ranks
/// where this machine can tell, instead of hanging.
///
/// Tested in tests/apps/train_distributed_test.cc (two-rank runs of `stowsim train`).

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace stowsim::model {

struct DistributedOptions {
  int world_size = 1;      ///< processes in the group
  int rank = 0;            ///< this process, 0 .. world_size - 1
  std::string rendezvous;  ///< "tcp://HOST:PORT" (rank 0 serves it) or "file:///PATH"
  double timeout_s = 600;  ///< joining, every collective and every wait for rank 0
};

/// `given` with the unset fields (world_size 0, rank -1, rendezvous "")
/// taken from the environment torchrun, Slurm scripts and Kubernetes set:
/// WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT (together "tcp://ADDR:PORT").
/// A field that is neither given nor in the environment gets its default
/// (one process, rank 0). Throws InputError naming the flag (or the variable)
/// for a world size < 1, a rank outside [0, world size), a malformed
/// rendezvous, a timeout <= 0, or world size > 1 without a rendezvous.
DistributedOptions ResolveDistributed(DistributedOptions given);

/// A c10d error in a collective: the lost rank(s) and what was under way.
class DistributedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether this build can train with more than one process (libgloo-dev was
/// found at build time).
bool DistributedAvailable();

/// A joined process group. Collectives block; all ranks must call them in
/// the same order with tensors of the same shape.
class ProcessGroup {
 public:
  /// Joins the group: blocks until all world_size ranks have joined, at most
  /// timeout_s. Throws DistributedError when they do not, InputError for
  /// options ResolveDistributed refuses or a build without Gloo.
  explicit ProcessGroup(const DistributedOptions& options);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const;
  int world_size() const;

  /// Sums the contiguous float tensor `flat` over the ranks, in place, in
  /// buckets of at most `kBucketFloats` values (the buckets' all-reduces run
  /// concurrently). `what` names the step in errors.
  static constexpr int64_t kBucketFloats = 1 << 20;  // 4 MiB
  void AllReduceSum(torch::Tensor flat, const std::string& what);
  /// Every rank's value, in rank order.
  std::vector<int64_t> AllGather(int64_t value, const std::string& what);
  void Barrier(const std::string& what);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stowsim::model
