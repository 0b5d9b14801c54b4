#include "model/distributed.h"

#include "common/error.h"

// Debian's and PyTorch's LibTorch build c10d with Gloo; its headers want this defined.
#ifndef USE_C10D_GLOO
#define USE_C10D_GLOO 1
#endif

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroup.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#ifdef USE_C10D_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace idvo::model {

namespace {

using Clock = std::chrono::steady_clock;

// An environment variable as an integer in [lo, hi]; `fallback` when unset.
int EnvironmentInteger(const char* name, int fallback, int lo, int hi) {
  const char* value = std::getenv(name);
  if (value == nullptr) return fallback;
  int v = 0;
  const char* end = value + std::strlen(value);
  const auto [ptr, ec] = std::from_chars(value, end, v);
  if (ec != std::errc() || ptr != end || ptr == value || v < lo || v > hi) {
    throw InputError(std::string("environment variable ") + name + "=\"" + value +
                     "\": expected an integer from " + std::to_string(lo) + " to " +
                     std::to_string(hi));
  }
  return v;
}

// The first line of a c10d / Gloo message (they carry a C++ stack trace after it).
std::string FirstLine(const std::string& what) {
  std::string line = what.substr(0, what.find('\n'));
  if (line.size() > 300) line = line.substr(0, 300) + "...";
  return line;
}

}  // namespace

WorkerPlace WorkerPlaceFromEnvironment() {
  WorkerPlace p;
  const bool rank_set = std::getenv("RANK") != nullptr;
  const bool world_set = std::getenv("WORLD_SIZE") != nullptr;
  if (!rank_set && !world_set) return p;
  if (rank_set != world_set)
    throw InputError(std::string("environment: ") + (rank_set ? "RANK" : "WORLD_SIZE") +
                     " is set without " + (rank_set ? "WORLD_SIZE" : "RANK") +
                     " (a data-parallel worker needs both, as torchrun sets them)");
  p.from_environment = true;
  p.world = EnvironmentInteger("WORLD_SIZE", 1, 1, 1 << 20);
  p.rank = EnvironmentInteger("RANK", 0, 0, p.world - 1);
  p.local_rank = EnvironmentInteger("LOCAL_RANK", p.rank, 0, 1 << 20);
  p.master_port = EnvironmentInteger("MASTER_PORT", 29500, 1, 65535);
  if (const char* addr = std::getenv("MASTER_ADDR")) p.master_addr = addr;
  if (p.master_addr.empty()) throw InputError("environment variable MASTER_ADDR is empty");
  return p;
}

struct Workers::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroup> group;
};

Workers::Workers(const WorkerPlace& place, DistBackend backend, const torch::Device& device,
                 double timeout_s)
    : place_(place), device_(device), timeout_s_(timeout_s) {
  if (!many()) return;
  const bool cuda = device.is_cuda();
  if (backend == DistBackend::kAuto) backend = cuda ? DistBackend::kNccl : DistBackend::kGloo;
  if (backend == DistBackend::kNccl && !cuda)
    throw InputError("--dist-backend nccl needs a CUDA device (--device cuda); gloo runs on CPU");
#ifndef USE_C10D_NCCL
  if (backend == DistBackend::kNccl)
    throw InputError("--dist-backend nccl: this LibTorch was built without NCCL (use gloo)");
#endif
  backend_name_ = backend == DistBackend::kNccl ? "nccl" : "gloo";
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000.0));
  impl_ = std::make_unique<Impl>();
  const std::string where = place_.master_addr + ":" + std::to_string(place_.master_port);
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(place_.master_port);
    so.isServer = place_.rank == 0;
    so.numWorkers = static_cast<size_t>(place_.world);
    so.waitWorkers = true;
    so.timeout = timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(place_.master_addr, so);
  } catch (const std::exception& e) {
    throw WorkerLost(Name() + ": the rendezvous at " + where +
                     " (MASTER_ADDR:MASTER_PORT) failed within " +
                     std::to_string(static_cast<int>(timeout_s)) +
                     " s (--dist-timeout): " + FirstLine(e.what()));
  }
  try {
    auto prefixed = c10::make_intrusive<c10d::PrefixStore>("idvo/", impl_->store);
    if (backend == DistBackend::kGloo) {
      auto options = c10d::ProcessGroupGloo::Options::create(timeout);
      // The loopback interface for one machine, the address the rendezvous resolves to for
      // several (GLOO_SOCKET_IFNAME picks an interface, as in PyTorch).
      if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME")) {
        options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
      } else if (place_.master_addr == "127.0.0.1" || place_.master_addr == "localhost") {
        options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
      } else {
        options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
      }
      options->threads = 2;
      impl_->group =
          c10::make_intrusive<c10d::ProcessGroupGloo>(prefixed, place_.rank, place_.world, options);
    } else {
#ifdef USE_C10D_NCCL
      // NCCL applies the timeout only in blocking-wait mode (a lost peer otherwise hangs).
      ::setenv("NCCL_BLOCKING_WAIT", "1", 0);
      auto options = c10d::ProcessGroupNCCL::Options::create();
      options->timeout = timeout;
      impl_->group =
          c10::make_intrusive<c10d::ProcessGroupNCCL>(prefixed, place_.rank, place_.world, options);
#endif
    }
  } catch (const std::exception& e) {
    throw WorkerLost(Name() + ": cannot join the " + backend_name_ + " group through " + where +
                     ": " + FirstLine(e.what()));
  }
}

Workers::~Workers() = default;

std::string Workers::Name() const {
  return "worker " + std::to_string(place_.rank) + " of " + std::to_string(place_.world);
}

void Workers::Lost(const char* what, const std::exception& e) const {
  throw WorkerLost(Name() + ": " + what + " failed (another worker died, hung past " +
                   std::to_string(static_cast<int>(timeout_s_)) +
                   " s of --dist-timeout or cannot be reached): " + FirstLine(e.what()));
}

void Workers::AllReduceSum(torch::Tensor* tensor, const char* what) {
  if (!many()) return;
  const auto start = Clock::now();
  Reduce(tensor, /*max=*/false, what);
  exchange_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  reduced_bytes_ += static_cast<double>(tensor->numel() * tensor->element_size());
}

void Workers::AllReduceMax(torch::Tensor* tensor, const char* what) {
  if (many()) Reduce(tensor, /*max=*/true, what);
}

void Workers::Reduce(torch::Tensor* tensor, bool max, const char* what) {
  try {
    // NCCL reduces device tensors only (the loss terms, the fingerprint are on the CPU).
    torch::Tensor t = backend_name_ == "nccl" ? tensor->to(device_) : *tensor;
    std::vector<at::Tensor> tensors = {t};
    c10d::AllreduceOptions o;
    o.reduceOp = max ? c10d::ReduceOp::MAX : c10d::ReduceOp::SUM;
    impl_->group->allreduce(tensors, o)->wait();
    if (!t.is_same(*tensor)) tensor->copy_(t);
  } catch (const std::exception& e) {
    Lost(what, e);
  }
}

void Workers::Broadcast(std::vector<torch::Tensor>* tensors, const char* what) {
  if (!many()) return;
  try {
    for (torch::Tensor& t : *tensors) {
      // Gloo broadcasts contiguous tensors; the result is copied back into views.
      std::vector<at::Tensor> one = {t.is_contiguous() ? t : t.contiguous()};
      impl_->group->broadcast(one)->wait();
      if (!one[0].is_same(t)) t.copy_(one[0]);
    }
  } catch (const std::exception& e) {
    Lost(what, e);
  }
}

void Workers::Barrier(const char* what) {
  if (!many()) return;
  try {
    impl_->group->barrier()->wait();
  } catch (const std::exception& e) {
    Lost(what, e);
  }
}

struct Workers::Pending {
  c10::intrusive_ptr<c10d::Work> work;
  std::string what;
  Clock::time_point start;
  double bytes = 0.0;
};

std::shared_ptr<Workers::Pending> Workers::StartAllReduceSum(const torch::Tensor& tensor,
                                                             const char* what) {
  auto pending = std::make_shared<Pending>();
  pending->what = what;
  pending->start = Clock::now();
  pending->bytes = static_cast<double>(tensor.numel() * tensor.element_size());
  if (!many()) return pending;
  try {
    std::vector<at::Tensor> tensors = {tensor};
    c10d::AllreduceOptions o;
    o.reduceOp = c10d::ReduceOp::SUM;
    pending->work = impl_->group->allreduce(tensors, o);
  } catch (const std::exception& e) {
    Lost(what, e);
  }
  return pending;
}

void Workers::Wait(const std::shared_ptr<Pending>& pending) {
  if (!pending->work) return;
  const auto start = Clock::now();
  try {
    pending->work->wait();
  } catch (const std::exception& e) {
    Lost(pending->what.c_str(), e);
  }
  // The time this worker waited (what the backward did not hide).
  exchange_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  reduced_bytes_ += pending->bytes;
}

std::vector<std::string> Workers::AllGather(const std::string& key, const std::string& mine) {
  if (!many()) return {mine};
  const std::string round = "gather/" + key + "/" + std::to_string(gathers_++) + "/";
  std::vector<std::string> all(static_cast<size_t>(place_.world));
  try {
    impl_->store->set(round + std::to_string(place_.rank),
                      std::vector<uint8_t>(mine.begin(), mine.end()));
    for (int r = 0; r < place_.world; ++r) {
      const std::vector<uint8_t> bytes = impl_->store->get(round + std::to_string(r));
      all[static_cast<size_t>(r)].assign(bytes.begin(), bytes.end());
    }
    // Everyone has read every key before any is removed (each worker removes its own).
    impl_->group->barrier()->wait();
    impl_->store->deleteKey(round + std::to_string(place_.rank));
  } catch (const std::exception& e) {
    Lost(("exchanging " + key).c_str(), e);
  }
  return all;
}

struct GradientBuckets::Bucket {
  std::vector<size_t> parameters;
  torch::Tensor flat;
  size_t expected = 0, arrived = 0;
  std::vector<bool> got;  // per parameter of the bucket
  std::shared_ptr<Workers::Pending> pending;
};

GradientBuckets::GradientBuckets(Workers* workers, const std::vector<torch::Tensor>& parameters,
                                 double bucket_mb)
    : workers_(workers),
      parameters_(parameters),
      overlap_(bucket_mb > 0.0),
      bucket_bytes_(overlap_ ? bucket_mb * 1e6 : std::numeric_limits<double>::infinity()) {
  slot_.assign(parameters_.size(), Slot{});
  if (!workers_->many()) return;
  hooked_.assign(parameters_.size(), false);
  for (size_t i = 0; i < parameters_.size(); ++i) {
    if (!parameters_[i].requires_grad()) continue;  // (LibTorch hooks need one)
    hooked_[i] = true;
    // The hook runs only while this object is armed (the trainer owns both).
    parameters_[i].register_hook([this, i](const torch::Tensor& gradient) {
      if (armed_) OnGradient(i, gradient);
    });
  }
}

GradientBuckets::~GradientBuckets() { armed_ = false; }

void GradientBuckets::Prepare() {
  if (!workers_->many()) return;
  std::vector<bool>
  requires(parameters_.size());
  for (size_t i = 0; i < parameters_.size(); ++i)
  requires[i] = hooked_[i] && parameters_[i].requires_grad();
  if (requires != planned_for_) {
    planned_for_ = requires;
    buckets_.clear();
    slot_.assign(parameters_.size(), Slot{});
    double bytes = 0.0;
    for (size_t k = parameters_.size(); k-- > 0;) {
      if (!requires[k]) continue;
      if (buckets_.empty() || bytes >= bucket_bytes_) {
        buckets_.push_back(std::make_unique<Bucket>());
        bytes = 0.0;
      }
      Bucket& b = *buckets_.back();
      b.parameters.push_back(k);
      bytes += static_cast<double>(parameters_[k].numel() * parameters_[k].element_size());
    }
    for (size_t bi = 0; bi < buckets_.size(); ++bi) {
      Bucket& b = *buckets_[bi];
      int64_t offset = 0;
      for (size_t j = 0; j < b.parameters.size(); ++j) {
        const size_t k = b.parameters[j];
        slot_[k] = {static_cast<int>(bi), offset, j};
        offset += parameters_[k].numel();
      }
      b.flat = torch::zeros({offset}, parameters_[b.parameters[0]].options().requires_grad(false));
      b.expected = b.parameters.size();
    }
  }
  for (auto& b : buckets_) {
    b->arrived = 0;
    b->got.assign(b->parameters.size(), false);
    b->pending.reset();
  }
  next_launch_ = 0;
  armed_ = true;
}

void GradientBuckets::OnGradient(size_t parameter, const torch::Tensor& gradient) {
  const Slot& slot = slot_[parameter];
  if (slot.bucket < 0) return;
  Bucket& b = *buckets_[static_cast<size_t>(slot.bucket)];
  torch::NoGradGuard no_grad;
  b.flat.narrow(0, slot.offset, gradient.numel()).copy_(gradient.reshape({-1}));
  if (!b.got[slot.position]) {
    b.got[slot.position] = true;
    ++b.arrived;
  }
  if (overlap_) LaunchReady();
}

// Buckets go out in order, on every worker alike, as soon as all before them have.
void GradientBuckets::LaunchReady() {
  while (next_launch_ < buckets_.size() &&
         buckets_[next_launch_]->arrived == buckets_[next_launch_]->expected) {
    Bucket& b = *buckets_[next_launch_];
    b.pending = workers_->StartAllReduceSum(b.flat, "averaging the gradients");
    ++next_launch_;
  }
}

void GradientBuckets::Finish() {
  if (!workers_->many()) return;
  armed_ = false;
  torch::NoGradGuard no_grad;
  // A parameter whose gradient never came contributes zeros.
  for (auto& b : buckets_) {
    int64_t offset = 0;
    for (size_t j = 0; j < b->parameters.size(); ++j) {
      const int64_t n = parameters_[b->parameters[j]].numel();
      if (!b->got[j]) b->flat.narrow(0, offset, n).zero_();
      offset += n;
    }
    b->arrived = b->expected;
  }
  LaunchReady();
  const double world = static_cast<double>(workers_->world());
  for (auto& b : buckets_) {
    workers_->Wait(b->pending);
    b->flat.div_(world);
    int64_t offset = 0;
    for (size_t k : b->parameters) {
      torch::Tensor& p = parameters_[k];
      const int64_t n = p.numel();
      const torch::Tensor averaged = b->flat.narrow(0, offset, n).view(p.sizes());
      if (p.grad().defined()) {
        p.mutable_grad().copy_(averaged);
      } else {
        p.mutable_grad() = averaged.clone();
      }
      offset += n;
    }
  }
}

}  // namespace idvo::model
