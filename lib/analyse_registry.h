// The report modules of `analyse` (analysis layer): one entry per analyse.what value. A module
// declares the tables (CSV files) it writes with their named columns, and the plots it draws name
// those columns; the list of analyse.what values and its --help text are generated from this
// registry (`analyse_modules()`, in lib/analyse_registry.cpp). Modules live in lib/analyse_*.cpp.
#pragma once
#include <string>
#include <vector>

#include "plot.h"
#include "stage_analyse.h"
#include "state.h"

namespace suff {

// A table a module writes: its file, its columns in order and what one row is.
struct TableSpec {
  std::string file;                   // "--out", or a name beside it: "<stem>_summary.csv", "<stem>_curve<k>.csv"
  std::vector<std::string> columns;
  std::string rows;                   // "one row per ..."
  std::string header() const;         // "a,b,c\n"
  bool has(const std::string& column) const;
};

struct AnalyseModule;
// One call of a module: the inputs, --out, its stem (--out without extension) and the parameters.
struct AnalyseJob {
  const std::vector<std::string>& inputs;
  const std::string& out;
  std::string stem;
  const AnalyseParams& p;
  const AnalyseModule& module;
  bool plotting() const { return p.plots && out != "-"; }
  // The module's table declared for `file` (e.g. "--out"); throws if the module declares none.
  const TableSpec& table(const std::string& file) const;
  // A plot series of `csv`, a file of the declared table `file`, by column names (checked against
  // the declaration here; plot_png resolves them against the file's header).
  PlotSeries series(const std::string& file, const std::string& csv, const std::string& x, const std::string& y,
                    const std::string& title, const std::string& style) const;
  // Writes header + rows of the declared table `file` to `path` (atomically).
  void write(const std::string& file, const std::string& path, const std::string& rows) const;
};

struct AnalyseModule {
  std::string name;
  std::string help;                   // what it computes and from which inputs
  std::vector<TableSpec> tables;
  void (*run)(const AnalyseJob&) = nullptr;
};

const std::vector<AnalyseModule>& analyse_modules();
// ConfigError naming the known values if `name` is not a module.
const AnalyseModule& analyse_module(const std::string& name);
std::vector<std::string> analyse_module_names();
std::string analyse_modules_help();   // the doc of analyse.what

// The modules (lib/analyse_lineage.cpp, analyse_structure.cpp, analyse_triaxial.cpp, analyse_report.cpp).
AnalyseModule module_value();
AnalyseModule module_extraction_table();
AnalyseModule module_detached_vs_threshold();
AnalyseModule module_detached_vs_cycles();
AnalyseModule module_psd();
AnalyseModule module_csd();
AnalyseModule module_slabs();
AnalyseModule module_force_pdf();
AnalyseModule module_coordination();
AnalyseModule module_triaxial_curves();
AnalyseModule module_strength_vs_erosion();
AnalyseModule module_detach_margin();
AnalyseModule module_export();
AnalyseModule module_xdmf();
AnalyseModule module_report();
AnalyseModule module_markdown();
AnalyseModule module_sweep();
AnalyseModule module_fragility();      // lib/analyse_fragility.cpp
AnalyseModule module_scaling();        // lib/analyse_scaling.cpp
AnalyseModule module_grid();          // lib/analyse_grid.cpp         // lib/analyse_sweep.cpp
AnalyseModule module_fidelity();      // lib/analyse_fidelity.cpp
AnalyseModule module_fidelity_rev();
AnalyseModule module_fidelity_map();
AnalyseModule module_ablation();
AnalyseModule module_fidelity_report();

// --- helpers shared by the modules ----------------------------------------------------------------
double fines_mass(const State& s);            // M0; InputError if the state has none
std::string csv_safe(std::string t);          // commas, quotes and newlines replaced by ';'
// Name of a pipeline state: the folder of g1.20/final.h5 or compress/triaxial.h5, else the file stem.
std::string basename_no_ext(const std::string& path);
// Label of input k: analyse.labels if given, else "i = <gradient>", else "not eroded (<name>)" for a
// state without erosion record, else the name.
std::vector<std::string> curve_labels(const AnalyseParams& p, const std::vector<std::string>& inputs,
                                      const std::vector<State>& states);
// read_state, refusing a state without particles (InputError naming the file): nothing to analyse.
State read_sample(const std::string& path);
std::vector<State> read_all(const std::vector<std::string>& inputs);
std::string curve_file(const std::string& stem, size_t k);   // <stem>_curve<k+1>.csv
void require_one_input(const AnalyseJob& j, const std::string& what_input = "");
void require_plotting(const AnalyseJob& j);   // UsageError for --out - when plots are on
const Table& triaxial_table(const State& s, const std::string& path);

}  // namespace suff
