// Validation of states before writing and after reading (no HDF5). Declarations and message formats:
// lib/state_io_validate.h.
#include "state_io_validate.h"

#include <limits>
#include <sstream>

#include "errors.h"
#include "state_io.h"

namespace suff::state_io_detail {

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

const std::set<std::string>& reserved_observables() {
  static const std::set<std::string> r{"stress", "unbalanced_force", "porosity"};
  return r;
}

bool valid_name(const std::string& n) {
  return !n.empty() && n != "." && n != ".." && n.find('/') == std::string::npos &&
         n.find('\0') == std::string::npos;
}

// ---------------------------------------------------------------------------------------------
// Write side

// Structural consistency of a State before writing (no HDF5 involved).
void check_structure(const State& s, const std::string& path) {
  auto bad = [&](const std::string& what) { throw RuntimeFailure(path + ": cannot write state: " + what); };
  const Particles& p = s.particles;
  const size_t N = p.size();
  auto req = [&](size_t n, const char* name) {
    if (n != N) bad(std::string("particles.") + name + " has " + std::to_string(n) + " entries, expected " + std::to_string(N));
  };
  req(p.velocity.size(), "velocity");
  req(p.angular_velocity.size(), "angular_velocity");
  req(p.radius.size(), "radius");
  req(p.mass.size(), "mass");
  req(p.id.size(), "id");
  req(p.fine.size(), "fine");
  auto opt = [&](size_t n, const char* name) {
    if (n != 0 && n != N) bad(std::string("particles.") + name + " has " + std::to_string(n) + " entries, expected 0 or " + std::to_string(N));
  };
  opt(p.fluid_force.size(), "fluid_force");
  opt(p.detached.size(), "detached");
  opt(p.active.size(), "active");
  opt(p.contact_count.size(), "contact_count");
  const Contacts& c = s.contacts;
  const size_t Nc = c.size();
  if (c.i2.size() != Nc || c.shift.size() != Nc || c.shear_force.size() != Nc || c.rolling_moment.size() != Nc)
    bad("contacts arrays i1, i2, shift, shear_force, rolling_moment differ in size");
  if ((c.normal.size() != Nc && !c.normal.empty()) || (c.normal_force.size() != Nc && !c.normal_force.empty()))
    bad("contacts.normal / normal_force must be empty or of the contacts' size");
  if (c.twisting_moment.size() != Nc && !c.twisting_moment.empty())
    bad("contacts.twisting_moment must be empty or of the contacts' size");
  for (size_t k = 0; k < Nc; ++k)
    if (c.i1[k] < 0 || c.i2[k] < 0 || static_cast<size_t>(c.i1[k]) >= N || static_cast<size_t>(c.i2[k]) >= N)
      bad("contact " + std::to_string(k) + " refers to slot " + std::to_string(c.i1[k]) + "/" +
          std::to_string(c.i2[k]) + " outside [0, " + std::to_string(N) + ")");
  for (const auto& [name, v] : s.scalars) {
    if (!valid_name(name) || reserved_observables().count(name)) bad("invalid or reserved scalar name '" + name + "'");
    if (s.series.count(name)) bad("name '" + name + "' is both a scalar and a series");
  }
  for (const auto& [name, v] : s.series)
    if (!valid_name(name) || reserved_observables().count(name)) bad("invalid or reserved series name '" + name + "'");
  for (const auto& [name, t] : s.tables) {
    if (!valid_name(name)) bad("invalid table name '" + name + "'");
    for (size_t r = 0; r < t.data.size(); ++r)
      if (t.data[r].size() != t.columns.size())
        bad("table '" + name + "' row " + std::to_string(r) + " has " + std::to_string(t.data[r].size()) +
            " values for " + std::to_string(t.columns.size()) + " columns");
  }
}

// ---------------------------------------------------------------------------------------------
// Read side

void input_fail(const std::string& file, const std::string& h5path, const std::string& what) {
  throw InputError(file + ": " + h5path + ": " + what);
}

void check_schema_version(const std::string& file, const std::vector<int64_t>& v) {
  const std::string sv = "/schema_version";
  if (v[0] > kSchemaMajor)
    input_fail(file, sv, "written by a newer version of suffusion: schema major " + std::to_string(v[0]) + " > " +
                             std::to_string(kSchemaMajor) + " (this program reads schema " +
                             std::to_string(kSchemaMajor) + ".x); upgrade suffusion");
  if (v[0] < 1 || v[1] < 0)
    input_fail(file, sv, "invalid schema version [" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + "]");
}

void check_flags(const std::string& file, const std::string& path, const std::vector<uint8_t>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] > 1)
      input_fail(file, path, "flag value " + std::to_string(static_cast<int>(v[i])) + " at index " + std::to_string(i) + " is not 0 or 1");
}

void check_cell_edges(const std::string& file, const Cell& cell) {
  for (int a = 0; a < 3; ++a) {
    if (!(cell.edges[a] > 0)) input_fail(file, "/cell/edges", "non-positive edge " + num(cell.edges[a]) + " on axis " + "xyz"[a]);
    if (!(cell.reference_edges[a] > 0))
      input_fail(file, "/cell/reference_edges", "non-positive edge " + num(cell.reference_edges[a]) + " on axis " + "xyz"[a]);
  }
}

void check_clock(const std::string& file, int64_t step, double time_step) {
  if (step < 0) input_fail(file, "/cell/step", "negative step " + std::to_string(step));
  if (time_step < 0) input_fail(file, "/cell/time_step", "negative time step " + num(time_step));
}

ServoMode servo_mode(const std::string& file, int32_t mode, int a) {
  if (mode != 0 && mode != 1)
    input_fail(file, "/cell/servo/mode", "mode " + std::to_string(mode) + " on axis " + "xyz"[a] + " is not 0 (strain_rate) or 1 (stress)");
  return static_cast<ServoMode>(mode);
}

void check_particle_count(const std::string& file, const std::string& path, long long n) {
  if (n > std::numeric_limits<int32_t>::max()) input_fail(file, path, "too many particles: " + std::to_string(n));
}

void check_box_edges(const std::string& file, const std::string& path, const std::vector<double>& box,
                     const Vec3& cell_edges) {
  for (int a = 0; a < 3; ++a) {
    if (!(box[a] > 0)) input_fail(file, path, "non-positive box edge " + num(box[a]) + " on axis " + "xyz"[a]);
    if (box[a] != cell_edges[a])
      input_fail(file, path, "box edge " + num(box[a]) + " on axis " + "xyz"[a] + " differs from /cell/edges " +
                                 num(cell_edges[a]));
  }
}

void check_contact_counts(const std::string& file, const std::string& path, const std::vector<int32_t>& count) {
  for (size_t i = 0; i < count.size(); ++i)
    if (count[i] < 0) input_fail(file, path, "negative count " + std::to_string(count[i]) + " at index " + std::to_string(i));
}

void check_particles(const std::string& file, const std::string& P, const Particles& p, const Vec3& edges) {
  const long long N = static_cast<long long>(p.id.size());
  auto which = [&](long long i) { return "particle id " + std::to_string(p.id[i]) + " (index " + std::to_string(i) + ")"; };
  for (long long i = 0; i < N; ++i) {
    if (!(p.radius[i] > 0)) input_fail(file, P + "/radius", "non-positive radius " + num(p.radius[i]) + " of " + which(i));
    if (!(p.mass[i] > 0)) input_fail(file, P + "/mass", "non-positive mass " + num(p.mass[i]) + " of " + which(i));
    for (int a = 0; a < 3; ++a) {
      const double x = p.position[i][a], L = edges[a];
      if (x < -L || x > 2 * L)
        input_fail(file, P + "/position/value",
                   which(i) + " has " + "xyz"[a] + " = " + num(x) + ", outside [-L, 2L] with L = " + num(L));
    }
  }
}

std::unordered_map<int64_t, int32_t> slots_by_id(const std::string& file, const std::string& path,
                                                 const std::vector<int64_t>& id) {
  std::unordered_map<int64_t, int32_t> slot;
  slot.reserve(id.size());
  for (size_t i = 0; i < id.size(); ++i) {
    auto [it, inserted] = slot.emplace(id[i], static_cast<int32_t>(i));
    if (!inserted)
      input_fail(file, path, "duplicate id " + std::to_string(id[i]) + " at indices " + std::to_string(it->second) + " and " + std::to_string(i));
  }
  return slot;
}

int32_t contact_slot(const std::string& file, const std::string& path,
                     const std::unordered_map<int64_t, int32_t>& slot, long long k, int64_t id) {
  auto a = slot.find(id);
  if (a == slot.end()) input_fail(file, path, "contact " + std::to_string(k) + " refers to unknown particle id " + std::to_string(id));
  return a->second;
}

void check_erosion(const std::string& file, const std::vector<double>& diameter, const std::vector<double>& mass) {
  for (size_t k = 0; k < diameter.size(); ++k) {
    if (!(diameter[k] > 0)) input_fail(file, "/erosion/diameter", "non-positive diameter " + num(diameter[k]) + " at index " + std::to_string(k));
    if (!(mass[k] > 0)) input_fail(file, "/erosion/mass", "non-positive mass " + num(mass[k]) + " at index " + std::to_string(k));
  }
}

}  // namespace suff::state_io_detail
