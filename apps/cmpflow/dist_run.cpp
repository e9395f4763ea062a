// cmpflow run on many ranks: connect, run this rank's share of the graph, finish or abort
// together.
#include "dist_run.hpp"

#include <unistd.h>

#include <iostream>
#include <memory>

#ifdef CMPFLOW_HAVE_C10D
#include <dlfcn.h>

#include <filesystem>

#include "cmpflow/c10d/c10d_communicator.hpp"
#endif

namespace cmpflow::cli {

#ifndef CMPFLOW_HAVE_C10D
int run_distributed(const c10d::DistSettings& s, const ResolvedGraph&, const Registry&,
                    std::atomic<bool>&, const std::function<int(Communicator&, std::string&)>&) {
  std::cerr << "error: a run of " << s.world_size << " ranks (" << s.source
            << ") needs the c10d communicator, which this cmpflow was built without "
               "(CMPFLOW_WITH_C10D=OFF or CMPFLOW_CORE_ONLY)\n";
  return 2;
}
#else
namespace {

c10d::Identity identity(const ResolvedGraph& g, const Registry& registry) {
  c10d::Identity id;
  id.graph_hash = g.hash();
  id.plugins.push_back(std::string("framework ") + CMPFLOW_VERSION);
  for (const auto& p : registry.plugins()) {
    id.plugins.push_back(p->name + " " + p->version + " " + p->build_hash);
  }
  return id;
}

// libcmpflow_c10d.so from the lib/ directory beside bin/ (build tree and install alike): loaded
// only by runs over many ranks, so that every other command starts without libtorch.
std::unique_ptr<c10d::C10dCommunicator> connect(const c10d::ConnectOptions& o) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto lib = exe.parent_path().parent_path() / "lib" / "libcmpflow_c10d.so";
  void* handle = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw Error("cannot load the c10d communicator " + lib.string() + ": " + dlerror());
  }
  using Connect = c10d::C10dCommunicator* (*)(const c10d::ConnectOptions*, std::string*);
  auto fn = reinterpret_cast<Connect>(dlsym(handle, c10d::kC10dConnectSymbol));
  if (fn == nullptr) throw Error(lib.string() + " has no " + c10d::kC10dConnectSymbol);
  std::string error;
  std::unique_ptr<c10d::C10dCommunicator> comm(fn(&o, &error));
  if (!comm) throw CommError(error);
  return comm;  // the library stays loaded for the process's life
}

}  // namespace

int run_distributed(const c10d::DistSettings& s, const ResolvedGraph& graph,
                    const Registry& registry, std::atomic<bool>& interrupt,
                    const std::function<int(Communicator&, std::string&)>& run_here) {
  c10d::ConnectOptions o;
  o.settings = s;
  o.identity = identity(graph, registry);
  const int rank = s.rank;
  auto told = std::make_shared<std::atomic<bool> >(false);  // on_lost printed the failure
  o.on_lost = [&interrupt, rank, told](const std::string& m) {
    print_line("error: rank " + std::to_string(rank) + ": " + m);
    *told = true;
    interrupt = true;
  };
  try {
    auto comm = connect(o);
    if (rank != 0) print_line("cmpflow: " + comm->describe() + " joined");
    std::string error;
    const int rc = run_here(*comm, error);
    if (!comm->failure().empty()) return 1;
    if (rc != 0) {
      comm->abort(error.empty() ? "exit code " + std::to_string(rc) : error);
      return rc;
    }
    comm->finish();
    return 0;
  } catch (const Error& e) {
    if (!*told) {
      print_line("error: rank " + std::to_string(rank) + " of " + std::to_string(s.world_size) +
                 ": " + e.what());
    }
    return 1;
  }
}
#endif

void print_line(const std::string& line) {
  const std::string all = line + "\n";
  std::cerr.flush();
  for (std::size_t done = 0; done < all.size();) {
    const ssize_t n = ::write(STDERR_FILENO, all.data() + done, all.size() - done);
    if (n <= 0) return;  // stderr is gone: nothing else to tell it
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace cmpflow::cli
