#include "model/distributed.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "core/errors.h"

#ifdef STOWSIM_HAVE_GLOO
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif

namespace stowsim::model {
namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

/// An integer from a flag or an environment variable, or InputError.
int ParseInt(const std::string& text, const std::string& file, const std::string& field) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || v < -1'000'000 || v > 1'000'000) {
    ThrowInputError(file, field, "\"" + text + "\"", "must be an integer");
  }
  return static_cast<int>(v);
}

/// The first line of a c10d or Gloo message (they append stack traces).
std::string FirstLine(const std::exception& e) {
  const std::string text = e.what();
  return text.substr(0, text.find('\n'));
}

struct Endpoint {
  std::string host;
  int port = 0;
};

/// "HOST:PORT" of a tcp:// rendezvous, or InputError naming `field`.
Endpoint ParseTcp(const std::string& rest, const std::string& file, const std::string& field,
                  const std::string& value) {
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) {
    ThrowInputError(file, field, value, "must be tcp://HOST:PORT or file:///PATH");
  }
  Endpoint e;
  e.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || p < 1 || p > 65535) {
    ThrowInputError(file, field, value, "the port must be an integer in [1, 65535]");
  }
  e.port = static_cast<int>(p);
  return e;
}

}  // namespace

DistributedOptions ResolveDistributed(DistributedOptions o) {
  std::string world_from = "--world-size", rank_from = "--rank", rdv_from = "--rendezvous";
  const std::string cli = "command line", env = "environment";
  std::string world_file = cli, rank_file = cli, rdv_file = cli;
  if (o.world_size == 0) {
    const std::string v = Env("WORLD_SIZE");
    o.world_size = v.empty() ? 1 : ParseInt(v, env, "WORLD_SIZE");
    if (!v.empty()) world_from = "WORLD_SIZE", world_file = env;
  }
  if (o.rank == -1) {
    const std::string v = Env("RANK");
    o.rank = v.empty() ? 0 : ParseInt(v, env, "RANK");
    if (!v.empty()) rank_from = "RANK", rank_file = env;
  }
  if (o.rendezvous.empty() && o.world_size > 1) {
    const std::string addr = Env("MASTER_ADDR"), port = Env("MASTER_PORT");
    if (!addr.empty() || !port.empty()) {
      if (addr.empty() || port.empty()) {
        ThrowInputError(env, addr.empty() ? "MASTER_ADDR" : "MASTER_PORT", "(unset)",
                        "MASTER_ADDR and MASTER_PORT go together");
      }
      o.rendezvous = "tcp://" + addr + ":" + port;
      rdv_from = "MASTER_ADDR:MASTER_PORT";
      rdv_file = env;
    }
  }
  if (o.world_size < 1) {
    ThrowInputError(world_file, world_from, std::to_string(o.world_size), "must be >= 1");
  }
  if (o.rank < 0 || o.rank >= o.world_size) {
    ThrowInputError(rank_file, rank_from, std::to_string(o.rank),
                    "must be in [0, " + std::to_string(o.world_size) + ") for a world size of " +
                        std::to_string(o.world_size));
  }
  if (!(o.timeout_s > 0) || !std::isfinite(o.timeout_s)) {
    std::ostringstream v;
    v << o.timeout_s;
    ThrowInputError(cli, "--timeout", v.str(), "must be > 0 seconds");
  }
  if (o.world_size > 1 && o.rendezvous.empty()) {
    ThrowInputError(world_file, world_from, std::to_string(o.world_size),
                    "more than one process needs --rendezvous tcp://HOST:PORT or "
                    "file:///PATH (or MASTER_ADDR and MASTER_PORT)");
  }
  if (!o.rendezvous.empty()) {
    const std::string& r = o.rendezvous;
    if (r.rfind("tcp://", 0) == 0) {
      ParseTcp(r.substr(6), rdv_file, rdv_from, r);
    } else if (r.rfind("file://", 0) == 0) {
      if (r.size() <= 7 || r[7] != '/') {
        ThrowInputError(rdv_file, rdv_from, r,
                        "a file rendezvous must be an absolute path, file:///PATH");
      }
    } else {
      ThrowInputError(rdv_file, rdv_from, r, "must be tcp://HOST:PORT or file:///PATH");
    }
  }
  return o;
}

#ifdef STOWSIM_HAVE_GLOO

bool DistributedAvailable() { return true; }

/// Whether process `pid` has ended: no such process, or a zombie (exited,
/// not yet reaped by its parent, which kill(pid, 0) still reports as alive).
bool ProcessEnded(pid_t pid) {
  if (kill(pid, 0) != 0 && errno == ESRCH) return true;
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  std::getline(in, stat);
  const size_t name_end = stat.rfind(')');  // "pid (name) state ..."
  return name_end != std::string::npos && name_end + 2 < stat.size() &&
         (stat[name_end + 2] == 'Z' || stat[name_end + 2] == 'X');
}

struct ProcessGroup::Impl {
  DistributedOptions options;
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::vector<std::string> hosts;
  std::vector<long> pids;

  std::chrono::milliseconds Timeout() const {
    return std::chrono::milliseconds(static_cast<int64_t>(options.timeout_s * 1000));
  }

  /// The ranks on this host whose process no longer exists. A killed peer
  /// closes its sockets before it has finished exiting, so its process is
  /// looked for again for up to a second before it counts as still running.
  std::string LostRanks() const {
    std::string me = hosts.empty() ? "" : hosts[static_cast<size_t>(options.rank)];
    std::ostringstream gone, here, elsewhere;
    int n_gone = 0, n_here = 0, n_else = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (true) {
      gone.str(""), here.str(""), elsewhere.str("");
      n_gone = n_here = n_else = 0;
      for (size_t r = 0; r < pids.size(); ++r) {
        if (static_cast<int>(r) == options.rank) continue;
        if (hosts[r] != me) {
          elsewhere << (n_else++ ? ", " : "") << r;
        } else if (ProcessEnded(static_cast<pid_t>(pids[r]))) {
          gone << (n_gone++ ? ", " : "") << "rank " << r << " (pid " << pids[r] << ")";
        } else {
          here << (n_here++ ? ", " : "") << r;
        }
      }
      if (n_gone || !n_here || std::chrono::steady_clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::ostringstream out;
    if (n_gone) out << "lost " << gone.str() << ": its process is gone";
    if (!n_gone) {
      out << "lost contact with the group (";
      if (n_here) out << "rank(s) " << here.str() << " on this host still run but did not answer";
      if (n_here && n_else) out << "; ";
      if (n_else) out << "rank(s) " << elsewhere.str() << " run on other hosts";
      out << ")";
    }
    return out.str();
  }

  /// "rank r of W: <problem> (<cause>; timeout T s)".
  [[noreturn]] void Throw(const std::string& problem, const std::exception& e) const {
    throw DistributedError("rank " + std::to_string(options.rank) + " of " +
                           std::to_string(options.world_size) + ": " + problem + " (" +
                           FirstLine(e) + "; timeout " +
                           std::to_string(static_cast<long>(options.timeout_s)) + " s)");
  }

  [[noreturn]] void Fail(const std::string& what, const std::exception& e) const {
    Throw(LostRanks() + " during " + what, e);
  }

  /// Issues a collective (`issue` returns its Work) and waits for it.
  template <typename Issue>
  void Run(const std::string& what, Issue issue) const {
    try {
      issue()->wait(Timeout());
    } catch (const DistributedError&) {
      throw;
    } catch (const std::exception& e) {
      Fail(what, e);
    }
  }
};

ProcessGroup::ProcessGroup(const DistributedOptions& given) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = ResolveDistributed(given);
  const DistributedOptions& o = m.options;
  const std::string& r = o.rendezvous;
  const std::string what = "the rendezvous at " + r;
  try {
    c10::intrusive_ptr<c10d::Store> base;
    if (r.rfind("tcp://", 0) == 0) {
      const Endpoint e = ParseTcp(r.substr(6), "command line", "--rendezvous", r);
      c10d::TCPStoreOptions so;
      so.port = static_cast<uint16_t>(e.port);
      so.isServer = o.rank == 0;
      so.numWorkers = static_cast<size_t>(o.world_size);
      so.waitWorkers = true;
      so.timeout = m.Timeout();
      base = c10::make_intrusive<c10d::TCPStore>(e.host, so);
    } else {
      base = c10::make_intrusive<c10d::FileStore>(r.substr(7), o.world_size);
    }
    base->setTimeout(m.Timeout());
    m.store = c10::make_intrusive<c10d::PrefixStore>("stowsim", base);
    // A file left by an earlier group would pair this run with stale keys.
    const int64_t joined = m.store->add("joined", 1);
    if (joined > o.world_size) {
      ThrowInputError(r, "rendezvous", std::to_string(joined - 1) + " ranks joined before",
                      "holds another group's keys (a file from an earlier run?); use a new "
                      "rendezvous file or port");
    }
    char host[256] = {0};
    gethostname(host, sizeof host - 1);
    const std::string who = std::string(host) + " " + std::to_string(static_cast<long>(getpid()));
    m.store->set("who/" + std::to_string(o.rank), std::vector<uint8_t>(who.begin(), who.end()));
    auto options = c10d::ProcessGroupGloo::Options::create(m.Timeout());
    const std::string iface = Env("GLOO_SOCKET_IFNAME");
    options->devices.push_back(iface.empty()
                                   ? c10d::ProcessGroupGloo::createDefaultDevice()
                                   : c10d::ProcessGroupGloo::createDeviceForInterface(iface));
    m.group = c10::make_intrusive<c10d::ProcessGroupGloo>(
        c10::make_intrusive<c10d::PrefixStore>("gloo", m.store), o.rank, o.world_size, options);
    for (int q = 0; q < o.world_size; ++q) {
      const std::vector<uint8_t> v = m.store->get("who/" + std::to_string(q));
      std::istringstream in(std::string(v.begin(), v.end()));
      std::string h;
      long pid = 0;
      in >> h >> pid;
      m.hosts.push_back(h);
      m.pids.push_back(pid);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    m.Throw("could not join " + what, e);
  }
}

ProcessGroup::~ProcessGroup() = default;

int ProcessGroup::rank() const { return impl_->options.rank; }
int ProcessGroup::world_size() const { return impl_->options.world_size; }

void ProcessGroup::AllReduceSum(torch::Tensor flat, const std::string& what) {
  TORCH_CHECK(flat.is_contiguous() && flat.dim() == 1, "AllReduceSum: a flat contiguous tensor");
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  for (int64_t start = 0; start < flat.numel(); start += kBucketFloats) {
    std::vector<at::Tensor> bucket = {
        flat.slice(0, start, std::min(flat.numel(), start + kBucketFloats))};
    c10d::AllreduceOptions ao;
    ao.timeout = impl_->Timeout();
    try {
      works.push_back(impl_->group->allreduce(bucket, ao));
    } catch (const std::exception& e) {
      impl_->Fail(what, e);
    }
  }
  for (const auto& w : works) impl_->Run(what, [&] { return w; });
}

std::vector<int64_t> ProcessGroup::AllGather(int64_t value, const std::string& what) {
  std::vector<at::Tensor> in = {torch::full({1}, value, torch::kInt64)};
  std::vector<std::vector<at::Tensor>> out(1);
  for (int q = 0; q < world_size(); ++q) out[0].push_back(torch::zeros({1}, torch::kInt64));
  impl_->Run(what, [&] { return impl_->group->allgather(out, in); });
  std::vector<int64_t> values;
  for (const at::Tensor& t : out[0]) values.push_back(t.item<int64_t>());
  return values;
}

void ProcessGroup::Barrier(const std::string& what) {
  c10d::BarrierOptions bo;
  bo.timeout = impl_->Timeout();
  impl_->Run(what, [&] { return impl_->group->barrier(bo); });
}

#else  // no Gloo in this build

bool DistributedAvailable() { return false; }

struct ProcessGroup::Impl {};

ProcessGroup::ProcessGroup(const DistributedOptions& given) {
  const DistributedOptions o = ResolveDistributed(given);
  ThrowInputError("command line", "--world-size", std::to_string(o.world_size),
                  "this stowsim was built without Gloo (apt-get install libgloo-dev, then "
                  "rebuild) and trains in one process only");
}
ProcessGroup::~ProcessGroup() = default;
int ProcessGroup::rank() const { return 0; }
int ProcessGroup::world_size() const { return 1; }
void ProcessGroup::AllReduceSum(torch::Tensor, const std::string&) {}
std::vector<int64_t> ProcessGroup::AllGather(int64_t value, const std::string&) { return {value}; }
void ProcessGroup::Barrier(const std::string&) {}

#endif

}  // namespace stowsim::model
