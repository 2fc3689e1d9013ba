// The frame shared by every executable (stages layer): common options, config resolution, state in
// and out, provenance, exit codes. A tool's main() declares its parameter structs and hands one
// function to run_tool(); all logic stays in lib/.
//
// Config resolution, lowest to highest priority: built-in defaults; the sections listed in
// `inherit` from the input state's stored config (the material of a sample travels with it);
// --config FILE (nested JSON, other tools' sections ignored); --set key=value in order.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "config.h"
#include "state.h"

namespace suff {

struct ToolContext {
  State state;             // the input state (or empty for tools without --in), transformed in place
  int threads = 1;
  bool quiet = false;
  std::string in_path, out_path;
  std::vector<std::string> inputs;  // every --in, in order (tools with many_inputs)
};

struct ToolSpec {
  std::string name;             // e.g. "compress"
  std::string summary;          // one line for --help
  bool needs_input = true;      // false for `pack`
  std::vector<std::string> inherit = {"dem"};  // sections inherited from the input state's config
  std::function<void(ConfigSchema&)> declare;  // registers the tool's parameter structs
  std::function<void(ToolContext&)> run;       // the stage itself; may throw suff::Error
  std::string extra_help;       // appended to --help
  // Tools that read states and write reports (analyse): --in may repeat, the input states are not
  // loaded by the frame (ctx.inputs), and `run` writes --out itself (atomically); no state written.
  bool writes_state = true;
  bool many_inputs = false;
};

// The path without its file extension: runs/x/triaxial.h5 -> runs/x/triaxial (files written beside an
// output are named from it).
std::string stem_of(const std::string& path);

// Write text to path atomically (temporary file in the same folder, then rename); "-" = stdout.
void write_text_atomic(const std::string& path, const std::string& text);

int run_tool(int argc, char** argv, const ToolSpec& spec);

const char* project_version();

// The memory this machine can give now (MemAvailable of /proc/meminfo, else the physical memory),
// in bytes; 0 when unknown.
double available_memory_bytes();
// The process's peak resident memory so far (the kernel's high-water mark, getrusage), in bytes:
// what each tool's closing line reports, and the benchmarks.
double peak_resident_bytes();
// Throws RuntimeFailure "<what> needs about X GB, more than the Y GB this machine has available"
// when `bytes` exceeds the available memory (nothing is checked when it is unknown). Called before a
// stage allocates what grows with the particle count, so that a sample too large for the machine is
// refused in a second instead of failing with std::bad_alloc after minutes.
void require_memory(const std::string& what, double bytes);

// A data file named in a config (e.g. pack.psd): as given if it exists (absolute, or relative to
// the working directory), else relative to the project root (the folder above the executable's
// bin/), so the shipped tables under data/ are found from any working directory.
std::string resolve_data_path(const std::string& path);

}  // namespace suff
