// The fitting tool of the constriction conductance model (session 15; lib/MODEL.md §3.5): builds the
// pore networks of the cubic lattices of tests/bench/bench_conductance.cpp (SC, BCC, FCC, 3 x 3 x 3 cells,
// exact and with centres moved by 1e-6; the drags of Zick & Homsy and of our LBM read from data/, so it
// runs from the project root) and of random arrays saved by `gen`, once, and re-solves them (CHOLMOD) for candidate conductance formulas
// of each throat's geometry, printing k_PFV / k_exact per case or per group. Scratch models, not the
// library's: the library's constriction model is "gen C 1.5 0.3 4" here (R_h^2 (r_c / R_h)^1.5
// (r_p,max / r_c)^0.3 = R_h^0.5 r_c^1.2 r_p^0.3).
//   explore_conductance gen DIR [n] [seed]   random arrays as bench_random_arrays makes them (RSA 0.30,
//                                            0.35; compressed at friction 0, 5, 10, 20, 30 deg) to DIR/*.txt
//   explore_conductance dump DIR             per-throat features of every case to DIR/throats_<case>.csv
//   explore_conductance eval DIR MODEL p1 p2 p3 [p4]   every case's ratio for one model
//   explore_conductance eval DIR - < LINES   one summary line per "MODEL p1 p2 p3 [p4]" line (a grid)
//   explore_conductance h5 STATE.h5          the three models on a saved state (e.g. polydisperse)
//   explore_conductance cost STATE.txt k     geometry and flow-solve time of the library's models on k^3
//                                            copies of a saved array
// Models: paper; orifice beta; pow C m beta (R_h^2 (r_c/R_h)^m / (1 + beta x Sampson ratio));
// gen C m n id (R_h^2 (r_c/R_h)^m x^n, x by id: 0 r_p,max/r_p,min, 1 mean r_p / r_c, 2 l / R, 3 A_f / A,
// 4 r_p,max / r_c, 5 r_p,min / r_c, 6 sqrt(A_f/pi) / r_c, 7 R_h / R); powa, powl, rcorif: other trials.
// Here r_p is the clearance of the pore centre from the facet's three spheres (equal spheres: the
// pore's inscribed radius) and r_c, r_p are floored at 0.01 of the mean radius.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cubic_lattices.h"
#include "random_arrays.h"
#include "dem.h"
#include "errors.h"
#include "flow_solver.h"
#include "stage_compress.h"
#include "stage_pack.h"
#include "state_io.h"

using namespace suff;

namespace {

struct Case {
  std::string name;
  double phi, k_exact;
  std::vector<Vec3> x;
  std::vector<double> r;
  Vec3 L;
};


void save(const std::string& path, const State& s) {
  std::ofstream f(path);
  f.precision(17);
  f << s.cell.edges[0] << " " << s.cell.edges[1] << " " << s.cell.edges[2] << "\n";
  for (size_t i = 0; i < s.particles.position.size(); ++i)
    f << s.particles.position[i][0] << " " << s.particles.position[i][1] << " " << s.particles.position[i][2] << " "
      << s.particles.radius[i] << "\n";
}

Case load(const std::string& path, const std::string& name) {
  std::ifstream f(path);
  Case c;
  c.name = name;
  f >> c.L[0] >> c.L[1] >> c.L[2];
  double a, b, d, r;
  double vs = 0;
  while (f >> a >> b >> d >> r) {
    c.x.push_back(Vec3(a, b, d));
    c.r.push_back(r);
    vs += 4.0 / 3.0 * M_PI * r * r * r;
  }
  c.phi = vs / (c.L[0] * c.L[1] * c.L[2]);
  c.k_exact = vdh_permeability(c.phi, 2 * c.r[0]);
  return c;
}

// The cubic arrays of the fit: Zick & Homsy's SC from phi 0.34 and our LBM BCC and FCC (the tables
// of bench_conductance), 3 x 3 x 3 cells, exact and jittered.
std::vector<Case> lattice_cases() {
  std::vector<CubicDragRow> rows;
  for (const CubicDragRow& r : read_cubic_drag_table("data/stokes_sc_arrays.csv"))
    if (r.solid_fraction >= 0.34) rows.push_back(r);
  for (const CubicDragRow& r : read_cubic_drag_table("data/stokes_cubic_arrays_lbm.csv", ",bcc,fcc,")) rows.push_back(r);
  std::vector<Case> out;
  const double step = 1e-3;
  const int cells = 3;
  for (const CubicDragRow& row : rows)
    for (bool jitter : {false, true}) {
      const auto& basis = cubic_lattice(row.lattice, "lattice_cases").basis;
      Case c;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%s_%.4f", row.lattice.c_str(), jitter ? "J" : "L", row.solid_fraction);
      c.name = buf;
      c.phi = row.solid_fraction;
      const double a = cubic_array_radius(step, c.phi, basis.size());
      c.k_exact = cubic_array_permeability(a, c.phi, row.K);
      cubic_array(basis, cells, step, a, jitter, c.x, c.r);
      c.L = Vec3(cells * step, cells * step, cells * step);
      out.push_back(c);
    }
  return out;
}

// Per-throat features for the candidate models.
struct F {
  double l, area, af, rh, rc, hi, hj, rpi, rpj, vi, vj, rmean, g0;
};

struct Net {
  Case c;
  PoreNetwork net;
  std::vector<F> f;
};

Net build(const Case& c) {
  FlowParams fp;
  fp.gradient = 1;
  NetworkOptions o = fp.network_options();
  o.details = true;
  Net n;
  n.c = c;
  n.net = build_pore_network(c.x, c.r, c.L, o, 1.0, fp.viscosity);
  const PoreNetwork& N = n.net;
  // pore inscribed radius: min over the tet's 4 spheres of |c - x| - R; use the facet's 3 spheres (same for
  // the power centre of equal spheres)
  for (size_t q = 0; q < N.throats.size(); ++q) {
    const Throat& t = N.throats[q];
    const ThroatDetail& d = N.throat_details[q];
    F f{};
    f.l = d.length;
    f.area = d.area;
    f.af = d.fluid_area;
    f.rh = d.hydraulic_radius;
    f.rc = d.constriction_radius;
    f.g0 = d.conductance;
    const Vec3 ci = N.pores[t.pore[0]].centre;
    const Vec3 cj = N.pores[t.pore[1]].centre + t.shift.cast<double>().cwiseProduct(N.edges);
    // facet vertex: sphere 0 position nearest to ci (unwrap)
    Vec3 v0 = c.x[t.sphere[0]];
    for (int k = 0; k < 3; ++k) v0[k] += N.edges[k] * std::round((ci[k] - v0[k]) / N.edges[k]);
    f.hi = (v0 - ci).dot(t.normal);
    f.hj = (cj - v0).dot(t.normal);
    double rpi = 1e9, rpj = 1e9, rm = 0;
    for (int k = 0; k < 3; ++k) {
      Vec3 xk = c.x[t.sphere[k]];
      for (int m = 0; m < 3; ++m) xk[m] += N.edges[m] * std::round((ci[m] - xk[m]) / N.edges[m]);
      rpi = std::min(rpi, (xk - ci).norm() - c.r[t.sphere[k]]);
      Vec3 xj = c.x[t.sphere[k]];
      for (int m = 0; m < 3; ++m) xj[m] += N.edges[m] * std::round((cj[m] - xj[m]) / N.edges[m]);
      rpj = std::min(rpj, (xj - cj).norm() - c.r[t.sphere[k]]);
      rm += c.r[t.sphere[k]] / 3;
    }
    f.rpi = rpi;
    f.rpj = rpj;
    f.vi = N.pores[t.pore[0]].void_volume;
    f.vj = N.pores[t.pore[1]].void_volume;
    f.rmean = rm;
    n.f.push_back(f);
  }
  return n;
}

double permeability(Net& n, const std::function<double(const F&)>& g) {
  for (size_t q = 0; q < n.net.throats.size(); ++q) n.net.throats[q].transmissibility = g(n.f[q]) / n.f[q].l;
  const Vec3 grad(0, 0, 9810.0);
  std::vector<double> p = solve_pressure(n.net, grad, "cholmod");
  for (size_t i = 0; i < p.size(); ++i) n.net.pores[i].pressure = p[i];
  const Vec3 u = superficial_velocity(n.net, p, grad);
  return -1e-3 * u.dot(grad) / grad.squaredNorm();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const std::string mode = argv[1], dir = argv[2];
  try {
    if (mode == "gen") {
      const int64_t n = argc > 3 ? std::atoll(argv[3]) : 1000, seed = argc > 4 ? std::atoll(argv[4]) : 1;
      std::filesystem::create_directories(dir);
      const double d = 1e-3;
      const std::string psd = dir + "/psd.csv";
      write_monosized_psd(psd, d);
      random_arrays(n, seed, psd, {0.30, 0.35}, [&](const std::string& kind, double setting, const State& s) {
        char b[64];
        if (kind == "rsa") std::snprintf(b, sizeof b, "/rsa_%.2f_s%lld.txt", setting, (long long)seed);
        else std::snprintf(b, sizeof b, "/comp_%02.0f_s%lld.txt", setting, (long long)seed);
        save(dir + b, s);
        std::fprintf(stderr, "%s\n", b);
      });
      return 0;
    }
    if (mode == "h5") {  // explore_conductance h5 STATE.h5: both models on a saved (polydisperse) state
      const State st = read_state(dir);
      double kh = 0;
      for (const char* model : {"hydraulic_radius", "orifice", "constriction"}) {
        FlowParams fp;
        fp.gradient = 1;
        fp.conductance_model = model;
        if (std::string(model) == "orifice") fp.orifice_weight = 0.3;
        fp.constrictions = true;
        const FlowResult res = solve_flow(st.particles.position, st.particles.radius, st.cell.edges, fp);
        if (kh == 0) kh = res.permeability;
        int closed = 0;
        for (const ThroatDetail& d : res.net.throat_details) closed += d.constriction_radius == 0;
        std::printf("%s: spheres %zu porosity %.4f k %.4g m2 (x%.3f of hydraulic_radius), %d iterations, residual %.2g, "
                    "throats %zu, closed (r_c = 0) %d, total %.3f s\n",
                    model, st.particles.position.size(), st.compute_porosity(), res.permeability, res.permeability / kh,
                    res.solver.iterations, res.max_flux_residual, res.net.throats.size(), closed, res.timings.total());
      }
      return 0;
    }
    if (mode == "cost") {  // explore_conductance cost STATE.txt k: geometry time of each model, k^3 copies
      Case c = load(dir, "x");
      const int k = argc > 3 ? std::atoi(argv[3]) : 2;
      std::vector<Vec3> x;
      std::vector<double> r;
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j)
          for (int m = 0; m < k; ++m)
            for (size_t q = 0; q < c.x.size(); ++q) {
              x.push_back(c.x[q] + Vec3(i * c.L[0], j * c.L[1], m * c.L[2]));
              r.push_back(c.r[q]);
            }
      const Vec3 L = c.L * k;
      PeriodicTriangulation tri = triangulate_periodic(x, r, L, 1.0, 1e-9);
      for (int rep = 0; rep < 3; ++rep)
        for (const char* model : {"hydraulic_radius", "constriction"}) {
          FlowParams fp;
          fp.conductance_model = model;
          NetworkOptions o = fp.network_options();
          const PoreNetwork n = build_pore_network(tri, o, 1.0, 1e-3);
          std::printf("%s spheres %zu throats %zu geometry %.4f s (%.1f ns/throat)\n", model, x.size(), n.throats.size(),
                      n.geometry_seconds, 1e9 * n.geometry_seconds / n.throats.size());
        }
      {
        FlowParams fp;
        fp.constrictions = true;
        const PoreNetwork n = build_pore_network(tri, fp.network_options(), 1.0, 1e-3);
        std::printf("hydraulic_radius + details (r_c computed) geometry %.4f s\n", n.geometry_seconds);
      }
      for (const char* model : {"hydraulic_radius", "constriction"}) {
        FlowParams fp;
        fp.gradient = 1;
        fp.conductance_model = model;
        const FlowResult res = solve_flow(x, r, L, fp);
        std::printf("%s solve_flow: triangulate %.3f geometry %.3f assemble %.3f factorise %.3f solve %.3f forces %.3f total %.3f s, %d iterations\n",
                    model, res.timings.triangulate, res.timings.geometry, res.timings.assemble, res.timings.factorise,
                    res.timings.solve, res.timings.forces, res.timings.total(), res.solver.iterations);
      }
      return 0;
    }
    std::vector<Case> cases = lattice_cases();
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".txt") cases.push_back(load(e.path().string(), e.path().stem().string()));
    std::sort(cases.begin(), cases.end(), [](const Case& a, const Case& b) { return a.name < b.name; });
    std::vector<Net> nets;
    for (const Case& c : cases) nets.push_back(build(c));
    if (mode == "dump") {
      for (const Net& n : nets) {
        std::ofstream o(dir + "/throats_" + n.c.name + ".csv");
        o << "l,area,af,rh,rc,hi,hj,rpi,rpj,vi,vj,rmean,g0\n";
        for (const F& f : n.f)
          o << f.l << "," << f.area << "," << f.af << "," << f.rh << "," << f.rc << "," << f.hi << "," << f.hj << "," << f.rpi
            << "," << f.rpj << "," << f.vi << "," << f.vj << "," << f.rmean << "," << f.g0 << "\n";
      }
      return 0;
    }
    if (mode == "eval") {
      const bool verbose = std::string(argv[3]) != "-";
      std::vector<std::string> lines;
      if (verbose) {
        std::string s;
        for (int i = 3; i < argc; ++i) s += std::string(argv[i]) + " ";
        lines.push_back(s);
      } else {
        std::string s;
        while (std::getline(std::cin, s))
          if (!s.empty()) lines.push_back(s);
      }
      for (const std::string& line : lines) {
        std::istringstream is(line);
        std::string model;
        double p1 = 0, p2 = 0, p3 = 0, p4 = 0;
        is >> model >> p1 >> p2 >> p3 >> p4;
        std::function<double(const F&)> g;
        const double cf = 1.0 / (2e-3);
        if (model == "paper") g = [&](const F& f) { return cf * f.af * f.rh * f.rh; };
        else if (model == "orifice")
          g = [&](const F& f) {
            const double a = std::sqrt(f.af / M_PI);
            return cf * f.af * f.rh * f.rh / (1 + p1 * 3 * M_PI * f.rh * f.rh / (2 * f.l * a));
          };
        else if (model == "pow")
          g = [&](const F& f) {
            const double a = std::sqrt(f.af / M_PI);
            return p1 * cf * f.af * f.rh * f.rh * std::pow(f.rc / f.rh, p2) / (1 + p3 * 3 * M_PI * f.rh * f.rh / (2 * f.l * a));
          };
        else if (model == "rcorif")  // constriction duct in series with an orifice of the constriction
          g = [&](const F& f) {
            const double gd = p1 * cf * f.af * f.rc * f.rc;
            const double go = std::pow(f.rc, p2) * std::pow(std::sqrt(f.af / M_PI), 3 - p2) / (3e-3) / p3;
            return gd / (1 + gd / (f.l * go));
          };
        else if (model == "gen")
          g = [&](const F& f) {
            const double fl = 1e-2 * f.rmean;
            const double ri = std::max(f.rpi, fl), rj = std::max(f.rpj, fl), rc = std::max(f.rc, fl);
            const int id = (int)p4;
            double x = 1;
            if (id == 0) x = std::max(ri, rj) / std::min(ri, rj);
            else if (id == 1) x = 0.5 * (ri + rj) / rc;
            else if (id == 2) x = f.l / f.rmean;
            else if (id == 3) x = f.af / f.area;
            else if (id == 4) x = std::max(ri, rj) / rc;
            else if (id == 5) x = std::min(ri, rj) / rc;
            else if (id == 6) x = std::sqrt(f.af / M_PI) / rc;
            else if (id == 7) x = f.rh / f.rmean;
            return p1 * cf * f.af * f.rh * f.rh * std::pow(rc / f.rh, p2) * std::pow(x, p3);
          };
        else if (model == "powa")
          g = [&](const F& f) {
            const double ri = std::max(f.rpi, 1e-3 * f.rmean), rj = std::max(f.rpj, 1e-3 * f.rmean);
            return p1 * cf * f.af * f.rh * f.rh * std::pow(f.rc / f.rh, p2) * std::pow(std::max(ri, rj) / std::min(ri, rj), p3);
          };
        else if (model == "powl")  // length: rp_i + rp_j blended
          g = [&](const F& f) {
            const double ri = std::max(f.rpi, 0.0), rj = std::max(f.rpj, 0.0);
            return p1 * cf * f.af * f.rh * f.rh * std::pow(f.rc / f.rh, p2) * std::pow(f.l / std::max(ri + rj, 1e-3 * f.rmean), p3);
          };
        else throw InputError("model?");
        std::map<std::string, std::pair<double, double>> range;
        double worst = 0, sum2 = 0;
        int cnt = 0;
        for (Net& n : nets) {
          const double k = permeability(n, g), ratio = k / n.c.k_exact;
          if (verbose) std::printf("%-18s phi %.4f ratio %.3f\n", n.c.name.c_str(), n.c.phi, ratio);
          std::string grp = n.c.name.substr(0, n.c.name.find('_'));
          if (grp.back() == 'J' || grp.back() == 'L') grp.pop_back();
          auto it = range.find(grp);
          if (it == range.end()) range[grp] = {ratio, ratio};
          else it->second = {std::min(it->second.first, ratio), std::max(it->second.second, ratio)};
          worst = std::max(worst, std::abs(std::log(ratio)));
          sum2 += std::log(ratio) * std::log(ratio);
          ++cnt;
        }
        std::printf("%-8s %7.4g %7.4g %7.4g |", model.c_str(), p1, p2, p3);
        for (auto& [k, v] : range) std::printf(" %s %.3f-%.3f", k.c_str(), v.first, v.second);
        std::printf(" | worst x%.3f rms %.3f\n", std::exp(worst), std::sqrt(sum2 / cnt));
      }
      return 0;
    }
  } catch (const std::exception& e) {  // ours, and a missing DIR (std::filesystem)
    std::fprintf(stderr, "explore_conductance: %s\n", e.what());
    return 1;
  }
  return 2;
}
