// Validation of states (io layer), internal to lib/state_io_*.cpp; no HDF5 involved.
//
// Write side: check_structure, the structural consistency of a State before it is written
// (RuntimeFailure "<file>: cannot write state: <problem>").
// Read side: the value checks the reader applies to what it has read, in the order it reads it
// (InputError "<file>: <hdf5 path>: <problem>", the message format of read_state). The reader itself
// checks presence, type class, shape and finiteness of every dataset (lib/state_io_reader.cpp).
#pragma once
#include <cstdint>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "state.h"

namespace suff::state_io_detail {

// A double as the error messages print it (17 significant digits).
std::string num(double v);
// Observable names the layout itself uses (not allowed as scalar or series names).
const std::set<std::string>& reserved_observables();
// A name usable as one HDF5 link name: non-empty, not "." or "..", no '/' or NUL.
bool valid_name(const std::string& n);

// ---- write side
void check_structure(const State& s, const std::string& path);

// ---- read side; `file` is the state file's name. Every function throws InputError.
[[noreturn]] void input_fail(const std::string& file, const std::string& h5path, const std::string& what);

// /schema_version [major, minor]: a newer major, or an invalid version, is refused.
void check_schema_version(const std::string& file, const std::vector<int64_t>& v);
// Every value 0 or 1.
void check_flags(const std::string& file, const std::string& path, const std::vector<uint8_t>& v);
// /cell/edges and /cell/reference_edges positive.
void check_cell_edges(const std::string& file, const Cell& cell);
// /cell/step and /cell/time_step non-negative.
void check_clock(const std::string& file, int64_t step, double time_step);
// /cell/servo/mode: 0 (strain_rate) or 1 (stress) per axis.
ServoMode servo_mode(const std::string& file, int32_t mode, int axis);
// The particle count fits the int32 slots.
void check_particle_count(const std::string& file, const std::string& path, long long n);
// The H5MD box edges: positive and equal to /cell/edges.
void check_box_edges(const std::string& file, const std::string& path, const std::vector<double>& box,
                     const Vec3& cell_edges);
// contact_count: non-negative.
void check_contact_counts(const std::string& file, const std::string& path, const std::vector<int32_t>& count);
// Radii and masses positive, positions within [-L, 2L] per axis (P = "/particles/soil").
void check_particles(const std::string& file, const std::string& P, const Particles& p, const Vec3& edges);
// Slot of every particle id; ids must be unique.
std::unordered_map<int64_t, int32_t> slots_by_id(const std::string& file, const std::string& path,
                                                 const std::vector<int64_t>& id);
// Slot of the particle id that contact k refers to (in `path`, /contacts/id1 or id2).
int32_t contact_slot(const std::string& file, const std::string& path,
                     const std::unordered_map<int64_t, int32_t>& slot, long long k, int64_t id);
// Erosion record: diameters and masses positive.
void check_erosion(const std::string& file, const std::vector<double>& diameter, const std::vector<double>& mass);

}  // namespace suff::state_io_detail
