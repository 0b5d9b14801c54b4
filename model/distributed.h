#pragma once

// Data-parallel training on PyTorch's own engine, c10d: a TCPStore for the rendezvous,
// ProcessGroupGloo for CPU tensors and ProcessGroupNCCL for CUDA ones (when this LibTorch was
// built with it). The c10d headers stay in distributed.cc.
//
// A worker learns its place the way torchrun and SLURM scripts tell it: RANK, WORLD_SIZE,
// LOCAL_RANK, MASTER_ADDR, MASTER_PORT. Without them the process is the only worker and nothing
// is exchanged.

#include "model/options.h"

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace idvo::model {

struct WorkerPlace {
  int rank = 0;
  int world = 1;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  bool from_environment = false;  // RANK/WORLD_SIZE were set
};

// torchrun's variables; a malformed one is an InputError naming it. Unset: one worker.
WorkerPlace WorkerPlaceFromEnvironment();

// An exchange between workers failed: a peer died, hung past --dist-timeout or could not be
// reached. One line, naming this worker and what it was doing.
class WorkerLost : public InputError {
 public:
  using InputError::InputError;
};

// The process group of one run. With one worker every call returns at once (sums and
// broadcasts leave the tensors as they are).
class Workers {
 public:
  // Joins the rendezvous at MASTER_ADDR:MASTER_PORT (rank 0 serves it) within `timeout_s`;
  // the backend is resolved from `device` when `backend` is auto.
  Workers(const WorkerPlace& place, DistBackend backend, const torch::Device& device,
          double timeout_s);
  ~Workers();
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  int rank() const { return place_.rank; }
  int world() const { return place_.world; }
  bool many() const { return place_.world > 1; }
  const std::string& backend_name() const { return backend_name_; }
  // "worker 1 of 2" (for messages).
  std::string Name() const;

  // In place, over every worker (`what` names the exchange in an error).
  void AllReduceSum(torch::Tensor* tensor, const char* what);
  void AllReduceMax(torch::Tensor* tensor, const char* what);
  // Rank 0's values in every worker's tensors (same shapes everywhere).
  void Broadcast(std::vector<torch::Tensor>* tensors, const char* what);
  void Barrier(const char* what);
  // An all-reduce (sum) started now and waited for later (the tensor must stay alive).
  struct Pending;
  std::shared_ptr<Pending> StartAllReduceSum(const torch::Tensor& tensor, const char* what);
  void Wait(const std::shared_ptr<Pending>& pending);
  // Every worker's bytes under `key`, in rank order, through the rendezvous store (for
  // results of different sizes: sharded validation, setup errors).
  std::vector<std::string> AllGather(const std::string& key, const std::string& mine);

  // Seconds spent in exchanges and bytes this worker sent into all-reduces (for the log).
  double exchange_seconds() const { return exchange_seconds_; }
  double reduced_bytes() const { return reduced_bytes_; }

 private:
  struct Impl;
  [[noreturn]] void Lost(const char* what, const std::exception& e) const;
  void Reduce(torch::Tensor* tensor, bool max, const char* what);
  WorkerPlace place_;
  torch::Device device_ = torch::kCPU;
  std::string backend_name_ = "none";
  std::unique_ptr<Impl> impl_;
  double timeout_s_ = 0.0;
  double exchange_seconds_ = 0.0;
  double reduced_bytes_ = 0.0;
  uint64_t gathers_ = 0;
};

// Gradients all-reduced bucket by bucket while the backward runs, as DDP's reducer does: the
// parameters, in reverse order (the last layers' gradients come first), are cut into buckets of
// about `bucket_mb`; a hook on each parameter copies its gradient into its bucket when autograd
// has it, and a full bucket is all-reduced asynchronously (in bucket order on every worker, so
// that the collectives match). Finish() waits for them, divides by the world size and writes
// the gradients. Parameters that take no gradient in a phase (requires_grad false) are left
// out; one that requires a gradient but gets none in a backward gets the others' average.
// With `bucket_mb` 0 every gradient goes into one bucket, all-reduced after the backward.
class GradientBuckets {
 public:
  GradientBuckets(Workers* workers, const std::vector<torch::Tensor>& parameters, double bucket_mb);
  ~GradientBuckets();
  GradientBuckets(const GradientBuckets&) = delete;
  GradientBuckets& operator=(const GradientBuckets&) = delete;
  // Before each backward (re-plans when the parameters that require a gradient changed).
  void Prepare();
  // After it.
  void Finish();

 private:
  struct Bucket;
  void OnGradient(size_t parameter, const torch::Tensor& gradient);
  void LaunchReady();
  Workers* workers_;
  std::vector<torch::Tensor> parameters_;
  bool overlap_;  // buckets sent during the backward (else one, after it)
  double bucket_bytes_;
  std::vector<bool> hooked_;       // parameters with a hook (those requiring a gradient at first)
  std::vector<bool> planned_for_;  // requires_grad of each parameter when last planned
  std::vector<std::unique_ptr<Bucket>> buckets_;
  struct Slot {
    int bucket = -1;  // -1: none (no gradient in this phase)
    int64_t offset = 0;
    size_t position = 0;  // in the bucket's parameters
  };
  std::vector<Slot> slot_;
  size_t next_launch_ = 0;
  bool armed_ = false;
};

}  // namespace idvo::model
