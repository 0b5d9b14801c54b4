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
    : place_(place), timeout_s_(timeout_s) {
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
  try {
    std::vector<at::Tensor> tensors = {*tensor};
    c10d::AllreduceOptions o;
    o.reduceOp = c10d::ReduceOp::SUM;
    impl_->group->allreduce(tensors, o)->wait();
  } catch (const std::exception& e) {
    Lost(what, e);
  }
  exchange_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  reduced_bytes_ += static_cast<double>(tensor->numel() * tensor->element_size());
}

void Workers::AllReduceMax(torch::Tensor* tensor, const char* what) {
  if (!many()) return;
  try {
    std::vector<at::Tensor> tensors = {*tensor};
    c10d::AllreduceOptions o;
    o.reduceOp = c10d::ReduceOp::MAX;
    impl_->group->allreduce(tensors, o)->wait();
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

void AverageGradients(Workers* workers, const std::vector<torch::Tensor>& parameters) {
  if (!workers->many()) return;
  std::vector<torch::Tensor> grads, flat;
  for (const torch::Tensor& p : parameters) {
    if (!p.grad().defined()) continue;
    grads.push_back(p.grad());
    flat.push_back(p.grad().reshape({-1}));
  }
  if (grads.empty()) return;
  torch::Tensor buffer = torch::cat(flat);
  workers->AllReduceSum(&buffer, "averaging the gradients");
  buffer.div_(static_cast<double>(workers->world()));
  int64_t offset = 0;
  for (torch::Tensor& g : grads) {
    const int64_t n = g.numel();
    g.copy_(buffer.slice(0, offset, offset + n).view(g.sizes()));
    offset += n;
  }
}

}  // namespace idvo::model
