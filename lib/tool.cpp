#include "tool.h"

#include <filesystem>

#include <omp.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <future>
#include <iostream>
#include <sstream>

#include "errors.h"
#include "progress.h"
#include "state_io.h"

namespace suff {

const char* project_version() { return "0.1.0"; }

namespace {

struct Options {
  std::string in, out, config;
  std::vector<std::string> ins;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false, brief = false, force = false, help = false, version = false;
};

// The option table: one place, from which parsing and --help are both derived.
struct OptionDecl {
  const char* name;
  const char* arg;  // nullptr for flags
  const char* doc;
};
constexpr size_t kAutoThreadsMin = 4000;

// On SIGINT/SIGTERM the temporary output (atomic_temp_path, state_io.h) is removed, so an
// interrupted tool never leaves a partial file; the target itself is only ever renamed into place.
char g_tmp_path[4096] = {0};
extern "C" void on_signal(int sig) {
  if (g_tmp_path[0]) ::unlink(g_tmp_path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}
void install_cleanup(const std::string& out) {
  const std::string tmp = atomic_temp_path(out);
  if (tmp.size() < sizeof g_tmp_path) std::memcpy(g_tmp_path, tmp.c_str(), tmp.size() + 1);
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);
  ::signal(SIGHUP, on_signal);
}

const OptionDecl kOptions[] = {
    {"--in", "FILE", "input state (HDF5)"},
    {"--out", "FILE", "output state (HDF5), written atomically; refused if it exists unless --force"},
    {"--config", "FILE", "experiment config (JSON: {\"section\": {\"key\": value}})"},
    {"--set", "KEY=VALUE", "override one parameter (repeatable); KEY is section.key or a unique key"},
    {"--threads", "N", "worker threads (default: all cores from 4000 particles up, else 1)"},
    {"--quiet", nullptr, "no progress on stderr"},
    {"--brief", nullptr, "no progress bars, only the line of the finished run with its time (the pipelines' default)"},
    {"--force", nullptr, "overwrite an existing output"},
    {"--help", nullptr, "this text"},
    {"--version", nullptr, "print the version"},
};

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    std::string a = argv[k];
    std::string val;
    bool has_eq = false;
    auto eq = a.find('=');
    if (a.rfind("--", 0) == 0 && eq != std::string::npos && a.substr(0, eq) != "--set") {
      val = a.substr(eq + 1);
      a = a.substr(0, eq);
      has_eq = true;
    }
    const OptionDecl* d = nullptr;
    for (const auto& x : kOptions)
      if (a == x.name) d = &x;
    if (!d) throw UsageError("unknown option \"" + a + "\" (see --help)");
    if (d->arg && !has_eq) {
      if (k + 1 >= argc) throw UsageError(a + " needs " + d->arg);
      val = argv[++k];
    }
    if (a == "--in") { o.in = val; o.ins.push_back(val); }
    else if (a == "--out") o.out = val;
    else if (a == "--config") o.config = val;
    else if (a == "--set") o.sets.push_back(val);
    else if (a == "--threads") {
      try {
        size_t pos = 0;
        o.threads = std::stoi(val, &pos);
        if (pos != val.size() || o.threads < 1 || o.threads > 1024) throw 0;
      } catch (...) {
        throw UsageError("--threads expects a whole number from 1 to 1024, got \"" + val + "\"");
      }
    } else if (a == "--quiet") o.quiet = true;
    else if (a == "--brief") o.brief = true;
    else if (a == "--force") o.force = true;
    else if (a == "--help") o.help = true;
    else if (a == "--version") o.version = true;
  }
  return o;
}

std::string help_text(const ToolSpec& spec, const ConfigSchema& schema) {
  std::ostringstream h;
  h << "usage: " << spec.name << (spec.needs_input ? " --in IN.h5" : "")
    << " --out OUT.h5 [--config F.json] [--set key=value]... [options]\n"
    << spec.summary << "\n\noptions:\n";
  for (const auto& x : kOptions)
    h << "  " << x.name << (x.arg ? std::string(" ") + x.arg : "") << "\n      " << x.doc << "\n";
  h << "\nparameters (section.key = default unit (type range)):\n" << schema.help();
  if (spec.needs_input && !spec.inherit.empty()) {
    h << "\nsections inherited from the input state's config:";
    for (const auto& s : spec.inherit) h << " " << s;
    h << "\n";
  }
  if (!spec.extra_help.empty()) h << "\n" << spec.extra_help << "\n";
  h << "\nexit codes: 0 success, 1 runtime failure (e.g. blow-up, no equilibrium), "
       "2 usage or config error, 3 bad or incompatible input file\n";
  return h.str();
}

bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string iso_date() {
  std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

void check_finite_state(const State& s) {
  const auto& p = s.particles;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() || !p.angular_velocity[i].allFinite())
      throw RuntimeFailure("result has a non-finite position or velocity (particle id " +
                           std::to_string(p.id[i]) + "); no output written");
  }
  if (!s.stress.allFinite()) throw RuntimeFailure("result stress is not finite; no output written");
}

}  // namespace

std::string resolve_data_path(const std::string& path) {
  if (path.empty() || path[0] == '/' || file_exists(path)) return path;
  char exe[4096];
  ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return path;
  exe[n] = 0;
  std::string dir(exe);
  for (int up = 0; up < 2; ++up) {  // strip the file name, then bin/
    auto slash = dir.rfind('/');
    if (slash == std::string::npos) return path;
    dir = dir.substr(0, slash);
  }
  std::string candidate = dir + "/" + path;
  return file_exists(candidate) ? candidate : path;
}

std::string stem_of(const std::string& path) {
  const auto dot = path.rfind('.'), slash = path.rfind('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) return path.substr(0, dot);
  return path;
}

void write_text_atomic(const std::string& path, const std::string& text) {
  if (path != "-") remove_stale_temporaries(path);
  if (path == "-") {
    std::cout << text << std::flush;
    return;
  }
  const std::string tmp = atomic_temp_path(path);
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw RuntimeFailure("cannot write " + path);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw RuntimeFailure("cannot rename " + tmp + " to " + path);
  }
}

double available_memory_bytes() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kb = 0;
  while (f >> key >> kb) {
    if (key == "MemAvailable:") return kb * 1024.0;
    f.ignore(256, '\n');
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0.0;
}

double peak_resident_bytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) * 1024.0;  // ru_maxrss is in KiB on Linux
}

void require_memory(const std::string& what, double bytes) {
  const double have = available_memory_bytes();
  if (have > 0 && bytes > have) {
    char msg[400];
    std::snprintf(msg, sizeof msg, "%s needs about %.2g GB, more than the %.2g GB this machine has available",
                  what.c_str(), bytes / 1e9, have / 1e9);
    throw RuntimeFailure(msg);
  }
}

// Two settings of the run-time environment that are read when the program loads, before main(): a
// tool started without them sets them and executes itself again (the pipelines export both, so their
// tool calls start once). The results depend on neither; a user's own setting of either is kept.
// - OpenMP threads that wait at a barrier spin by default (libgomp: about 300,000 spins). On a
//   machine whose cores are busy with other work (make -j2 of two tools, a second user) the spinning
//   thread steals the core the others need, and 2 threads ran 4x slower than 1 (issue 14, finding
//   14): OMP_WAIT_POLICY=passive.
// - malloc on transparent huge pages (glibc's tunable glibc.malloc.hugetlb=1, glibc >= 2.35; older
//   ones ignore it). A tool touches tens to hundreds of MB of fresh memory once; with 4 KiB pages the
//   kernel's page faults took about 10 % of a flow job (perf). With 2 MiB pages a flow job at 5,000
//   spheres takes 0.23 s instead of 0.31 s, and an extraction's four tools at 10,000 particles 10 %
//   less, for 1-2 MB more peak memory (README, "Performance").
// - no separate mmap for large blocks (mallopt M_MMAP_MAX = 0, unless the user's GLIBC_TUNABLES set
//   glibc.malloc.mmap_max): every vector of more than 128 KiB was mapped fresh and unmapped when freed,
//   so the triangulation's and the network's growing vectors were zeroed by the kernel again and
//   again. Open MPI, linked into flow and detach until session 13, had set this for them; without it
//   a flow job at 5,000 spheres took 0.21 s instead of 0.19 s, and at 100,000 4.47 s instead of
//   3.80 s (triangulation 1.58 -> 1.07 s), for 8 MB (2 %) more peak memory.
// - the heap grows by 32 MiB at a time and is not given back while the tool runs (the tunables
//   glibc.malloc.top_pad and glibc.malloc.trim_threshold; glibc's defaults are 128 KiB). Set at the
//   start, the padding puts the heap on huge pages from its first allocation: a flow job at 5,000
//   spheres takes about 370-540 page faults instead of about 1,170, and 157 ms instead of 162
//   (medians of 40 alternating runs), for 1.5-3 MB more peak memory (2.5-4 MB at 100,000 spheres).
//   mallopt() after the start gave no fewer faults. Untouched padding is no resident memory.
constexpr const char* kMallocTunables[] = {"glibc.malloc.hugetlb=1", "glibc.malloc.top_pad=33554432",
                                           "glibc.malloc.trim_threshold=1073741824"};
static void ensure_runtime_environment(char** argv) {
  bool again = false;
  if (!std::getenv("OMP_WAIT_POLICY")) {
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    again = true;
  }
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string t = tunables ? tunables : "";
  for (const char* tunable : kMallocTunables) {
    const std::string name(tunable, std::strchr(tunable, '=') - tunable);
    if (t.find(name) != std::string::npos) continue;
    t += (t.empty() ? "" : ":") + std::string(tunable);
    again = true;
  }
  if (again) {
    ::setenv("GLIBC_TUNABLES", t.c_str(), 1);
    ::execv("/proc/self/exe", argv);
  }
  // exec failed (no /proc): go on with the runtime's defaults
  if (t.find("glibc.malloc.mmap_max") == std::string::npos) ::mallopt(M_MMAP_MAX, 0);
}

int run_tool(int argc, char** argv, const ToolSpec& spec) {
  ensure_runtime_environment(argv);
  const auto t_start = std::chrono::steady_clock::now();
  ConfigSchema schema;
  try {
    spec.declare(schema);
    Options o = parse(argc, argv);
    if (o.help) {
      std::cout << help_text(spec, schema);
      return 0;
    }
    if (o.version) {
      std::cout << spec.name << " " << project_version() << "\n";
      return 0;
    }
    if (spec.needs_input && o.in.empty()) throw UsageError("missing --in FILE (see --help)");
    if (!spec.needs_input && !o.in.empty()) throw UsageError(spec.name + " takes no --in");
    if (!spec.many_inputs && o.ins.size() > 1) throw UsageError(spec.name + " takes one --in");
    if (o.out.empty()) throw UsageError("missing --out FILE (see --help)");
    if (o.out == "-" && spec.writes_state)
      throw UsageError(spec.name + " writes an HDF5 state: --out - (standard output) is for analyse's tables; give a file");
    for (const auto& in : o.ins) {
      // the same file under another name (./x.h5, a symlink, a hard link) is the same file
      std::error_code ec;
      if (in == o.out || (o.out != "-" && std::filesystem::exists(o.out, ec) && std::filesystem::equivalent(in, o.out, ec)))
        throw UsageError("--out " + o.out + " must differ from the input " + in +
                         " (it is the same file; inputs are never modified)");
    }
    if (o.out != "-") {
      // only a regular file is ever replaced: never a device, a FIFO, a socket or a folder
      std::error_code ec;
      const auto st = std::filesystem::status(o.out, ec);
      if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
        throw UsageError("--out " + o.out + " exists and is not a regular file (a device, FIFO, socket or folder); "
                         "it is never replaced, even with --force");
    }
    if (o.out != "-" && file_exists(o.out) && !o.force)
      throw UsageError("output " + o.out + " exists; pass --force to overwrite it");

    if (o.out != "-") {
      // what a killed run of this output's folder left behind (a resume starts here)
      const int stale = remove_stale_temporaries(o.out);
      if (stale > 0 && !o.quiet)
        std::fprintf(stderr, "%s: removed %d stale temporary file%s of killed runs beside %s\n", spec.name.c_str(),
                     stale, stale == 1 ? "" : "s", o.out.c_str());
      install_cleanup(o.out);
    }
    ToolContext ctx;
    ctx.in_path = o.in;
    ctx.out_path = o.out;
    ctx.inputs = o.ins;
    ctx.quiet = o.quiet;
    Progress::global_quiet() = o.quiet;
    Progress::global_brief() = o.brief;

    // The input's SHA-256 for the provenance, computed beside the run (it reads the whole file
    // again: 3 ms at 5,000 particles, 40 ms at 100,000) and collected before the output is written.
    std::future<std::string> input_sha;
    if (spec.needs_input && spec.writes_state) {
      input_sha = std::async(std::launch::async, file_sha256, o.in);
      ctx.state = read_state(o.in);
      schema.apply_sections(ctx.state.config, spec.inherit, o.in + " (/parameters/config)");
    }
    // Threads: as asked; by default all cores for large samples and one below kAutoThreadsMin
    // particles, where fork/join costs more than it saves (and is ruinous on a loaded machine).
    const size_t n = ctx.state.particles.size();
    ctx.threads = o.threads > 0 ? o.threads : (n >= kAutoThreadsMin ? omp_get_num_procs() : 1);
    omp_set_num_threads(ctx.threads);
    if (!o.config.empty()) {
      schema.apply_json(read_config_file(o.config), o.config);
    }
    for (const auto& kv : o.sets) schema.apply_set(kv);

    spec.run(ctx);
    if (!spec.writes_state) return 0;

    // The effective config: the lineage's stored sections, with this tool's sections replaced.
    nlohmann::json eff = ctx.state.config.is_object() ? ctx.state.config : nlohmann::json::object();
    nlohmann::json mine = schema.to_json();
    for (auto it = mine.begin(); it != mine.end(); ++it) eff[it.key()] = it.value();
    ctx.state.config = eff;

    std::ostringstream cmd;
    for (int k = 0; k < argc; ++k) cmd << (k ? " " : "") << argv[k];
    ctx.state.provenance.push_back(
        {spec.name, project_version(), cmd.str(), input_sha.valid() ? input_sha.get() : std::string(), iso_date()});
    check_finite_state(ctx.state);
    write_state_atomic(ctx.state, o.out);
    // one line per finished tool, with its time (shown with --brief too: the pipelines' line per stage)
    // and its peak resident memory (the process's high-water mark, state and engine included)
    char done[200];
    std::snprintf(done, sizeof done, "wrote %zu particles in %.2f s, peak memory %.1f MiB", ctx.state.particles.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(),
                  peak_resident_bytes() / (1024.0 * 1024.0));
    Progress::result_line(spec.name, std::string(done) + " to " + o.out);
    return 0;
  } catch (const Error& e) {
    std::cerr << spec.name << ": error: " << e.what() << "\n";
    return static_cast<int>(e.code);
  } catch (const std::exception& e) {
    std::cerr << spec.name << ": internal error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::runtime_failure);
  }
}

}  // namespace suff
