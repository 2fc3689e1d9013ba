// Analyses on hand-made states with analytic answers: Zm (paper eq. 9) and the rattler share, the
// normalised force PDF, exact sphere-cap volumes of the porosity slabs (periodic), PSD by mass, the
// eroded-mass ratios, the critical gradients of the detachment criterion and the VTK export layout.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "analysis.h"
#include "csv_table.h"
#include "errors.h"
#include "export_vtk.h"

using namespace suff;

namespace {
// n particles of radius r along a line, cell 1 x 1 x 1; contacts given as pairs.
State hand_made(size_t n, const std::vector<std::pair<int, int>>& pairs, double r = 0.05) {
  State s;
  s.cell.edges = s.cell.reference_edges = Vec3(1, 1, 1);
  s.particles.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s.particles.position[i] = Vec3(0.1 * i + 0.05, 0.5, 0.5);
    s.particles.radius[i] = r;
    s.particles.mass[i] = 1.0;
    s.particles.id[i] = 100 + static_cast<int64_t>(i);
    s.particles.fine[i] = 0;
  }
  for (auto [a, b] : pairs) {
    s.contacts.i1.push_back(a);
    s.contacts.i2.push_back(b);
    s.contacts.shift.push_back(Int3(0, 0, 0));
    s.contacts.shear_force.push_back(Vec3::Zero());
    s.contacts.rolling_moment.push_back(Vec3::Zero());
    s.contacts.normal.push_back(Vec3(1, 0, 0));
    s.contacts.normal_force.push_back(Vec3(-1, 0, 0));
  }
  return s;
}
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST(Coordination, MechanicalCoordinationOnHandMadeContacts) {
  // contacts 0-1 0-2 1-2 2-3 0-4; particle 5 has none: counts 3 2 3 1 1 0
  State s = hand_made(6, {{0, 1}, {0, 2}, {1, 2}, {2, 3}, {0, 4}});
  auto z = contacts_per_particle(s);
  EXPECT_EQ(z, (std::vector<int>{3, 2, 3, 1, 1, 0}));
  // Zm = (2 Nc - N1) / (Np - N0 - N1) = (10 - 2) / (6 - 1 - 2)
  EXPECT_DOUBLE_EQ(mechanical_coordination(z), 8.0 / 3.0);
  // fines: particles 1 (2 contacts, mass 1), 3 (1 contact, mass 2), 5 (0 contacts, mass 3)
  s.particles.fine = {0, 1, 0, 1, 0, 1};
  s.particles.mass = {1, 1, 1, 2, 1, 3};
  auto r = coordination_report(s);
  EXPECT_EQ(r.n0, 1);
  EXPECT_EQ(r.n1, 2);
  EXPECT_EQ(r.contacts, 5);
  EXPECT_DOUBLE_EQ(r.zm, 8.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.rattler_fines_mass_share, 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.rattler_number_share, 3.0 / 6.0);
  EXPECT_EQ(r.histogram_fine, (std::vector<int64_t>{1, 1, 1, 0}));
  EXPECT_EQ(r.histogram_coarse, (std::vector<int64_t>{0, 1, 0, 2}));
}

TEST(Coordination, NoContactsGivesZero) {
  State s = hand_made(3, {});
  EXPECT_EQ(mechanical_coordination(contacts_per_particle(s)), 0.0);
}

TEST(ForcePdf, NormalisedHistogramOfHandMadeForces) {
  State s = hand_made(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}});
  const double mag[4] = {1, 1, 2, 4};  // mean 2 -> normalised 0.5 0.5 1 2
  for (int c = 0; c < 4; ++c) s.contacts.normal_force[c] = Vec3(0, -mag[c] * 0.6, mag[c] * 0.8);
  auto f = normal_force_magnitudes(s);
  ASSERT_EQ(f.size(), 4u);
  EXPECT_NEAR(f[3], 4.0, 1e-15);
  Histogram h = normalised_pdf(f, 4);  // bins of width 0.5 over [0, 2]
  EXPECT_DOUBLE_EQ(h.width, 0.5);
  EXPECT_EQ(h.count, (std::vector<int64_t>{0, 2, 1, 1}));
  EXPECT_EQ(h.centre, (std::vector<double>{0.25, 0.75, 1.25, 1.75}));
  EXPECT_EQ(h.density, (std::vector<double>{0, 1, 0.5, 0.5}));
  double integral = 0;
  for (double d : h.density) integral += d * h.width;
  EXPECT_DOUBLE_EQ(integral, 1.0);
  s.contacts.normal_force.clear();
  EXPECT_THROW(normal_force_magnitudes(s), InputError);
}

TEST(Slabs, SphereCapVolumes) {
  const double r = 0.1, V = 4.0 / 3.0 * kPi * r * r * r;
  auto cap = [&](double h) { return kPi * h * h * (3 * r - h) / 3; };
  EXPECT_NEAR(sphere_slab_volume(0.5, r, 0.0, 1.0, 1.0), V, 1e-15);          // whole sphere
  EXPECT_NEAR(sphere_slab_volume(0.5, r, 0.5, 1.0, 1.0), V / 2, 1e-15);      // half
  EXPECT_NEAR(sphere_slab_volume(0.5, r, 0.57, 0.9, 1.0), cap(0.03), 1e-15); // cap of height 0.03
  EXPECT_NEAR(sphere_slab_volume(0.5, r, 0.0, 0.45, 1.0), cap(0.05), 1e-15);
  EXPECT_EQ(sphere_slab_volume(0.5, r, 0.7, 0.9, 1.0), 0.0);
  // periodic: the sphere at 0.05 pokes through z = 0 into the top slab [0.9, 1) with a cap of 0.05
  EXPECT_NEAR(sphere_slab_volume(0.05, r, 0.9, 1.0, 1.0), cap(0.05), 1e-15);
  EXPECT_NEAR(sphere_slab_volume(0.05, r, 0.0, 0.9, 1.0), V - cap(0.05), 1e-15);
  // slabs that partition the period always add up to the whole sphere
  double sum = 0;
  for (int k = 0; k < 7; ++k) sum += sphere_slab_volume(0.97, r, k / 7.0, (k + 1) / 7.0, 1.0);
  EXPECT_NEAR(sum, V, 1e-15);
}

TEST(Slabs, PorosityAndLocalPsdOfAHandMadeState) {
  // cell 1 x 1 x 1, three slabs along z: [0,1/3), [1/3,2/3), [2/3,1).
  State s = hand_made(3, {});
  const double r = 0.1;
  s.particles.position[0] = Vec3(0.2, 0.2, 0.5);        // middle, whole
  s.particles.position[1] = Vec3(0.5, 0.5, 0.0);        // centre on z = 0: half bottom, half top (periodic)
  s.particles.position[2] = Vec3(0.8, 0.8, 1.0 / 3.0);  // centre on the bottom/middle plane
  s.particles.radius = {r, r, 0.05};
  s.particles.mass = {1, 1, 0.125};
  s.particles.fine = {0, 0, 1};
  const double V = 4.0 / 3.0 * kPi * r * r * r, v = V / 8;
  auto sl = slab_analysis(s, 2, 3);
  ASSERT_EQ(sl.size(), 3u);
  const double vol = 1.0 / 3.0;
  EXPECT_NEAR(sl[0].porosity, 1 - (V / 2 + v / 2) / vol, 1e-12);
  EXPECT_NEAR(sl[1].porosity, 1 - (V + v / 2) / vol, 1e-12);
  EXPECT_NEAR(sl[2].porosity, 1 - (V / 2) / vol, 1e-12);
  // mean of equal slabs = global porosity
  EXPECT_NEAR((sl[0].porosity + sl[1].porosity + sl[2].porosity) / 3, 1 - (2 * V + v), 1e-12);
  // centres: particle 1 at z = 0 -> bottom; particle 2 exactly on 1/3 -> middle (upper slab)
  EXPECT_EQ(sl[0].count, 1);
  EXPECT_EQ(sl[1].count, 2);
  EXPECT_EQ(sl[2].count, 0);
  EXPECT_NEAR(sl[1].fines_mass_fraction, 0.125 / 1.125, 1e-15);
  EXPECT_DOUBLE_EQ(sl[0].d50, 0.2);
  EXPECT_EQ(sl[2].d50, 0.0);
}

TEST(PsdByMass, CumulativeCurveAndQuantiles) {
  auto c = cumulative_by_weight({3, 1, 2, 2}, {1, 1, 1, 1});
  EXPECT_EQ(c.x, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(c.fraction, (std::vector<double>{0.25, 0.75, 1.0}));
  EXPECT_DOUBLE_EQ(curve_quantile(c, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(curve_quantile(c, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(curve_quantile(c, 1.0), 3.0);
  EXPECT_TRUE(cumulative_by_weight({}, {}).x.empty());
}

TEST(ErosionRecord, ErodedRatios) {
  State s = hand_made(2, {});
  EXPECT_EQ(eroded_ratio(s, true), 0.0);  // no M0
  s.scalars["fines_mass_initial"] = 10;
  s.erosion.push_back({1, 1e-4, 2.0, 1, 1, 0.5, 1, 1});
  s.erosion.push_back({2, 1e-4, 3.0, 0, 1, 0.5, 1, 1});
  EXPECT_DOUBLE_EQ(eroded_ratio(s, false), 0.5);
  EXPECT_DOUBLE_EQ(eroded_ratio(s, true), 0.2);
}

namespace {
// Six particles for the detachment margin, fluid forces at i = 0.5. Contacts and |Fc| (N):
//   0-1: 1, 0-2: 3 (normal 1.8 + shear 2.4, at right angles), 1-2: 2, 2-3: 4, 4-1: 5, 4-2: 1.
//   particle  fine  contacts  <|Fc|>  |Ff|    mass
//   0         1     2         2       0.025   1
//   1         0     3         8/3     0.1     10
//   2         1     4         2.5     0.5     2
//   3         1     1         4       1       0.5    (rattler)
//   4         1     2         3       0       3      (no fluid force)
//   5         1     0         -       0.3     0.25   (rattler)
State margin_state() {
  State s = hand_made(6, {{0, 1}, {0, 2}, {1, 2}, {2, 3}, {4, 1}, {4, 2}});
  const double mag[6] = {1, 3, 2, 4, 5, 1};
  for (int c = 0; c < 6; ++c) s.contacts.normal_force[c] = Vec3(-mag[c], 0, 0);
  s.contacts.normal_force[1] = Vec3(-1.8, 0, 0);
  s.contacts.shear_force[1] = Vec3(0, 2.4, 0);
  s.particles.fine = {1, 0, 1, 1, 1, 1};
  s.particles.mass = {1, 10, 2, 0.5, 3, 0.25};
  s.particles.fluid_force = {Vec3(0, 0, 0.025), Vec3(0, 0.06, 0.08), Vec3(0.3, 0, 0.4), Vec3(0, 0, 1),
                             Vec3::Zero(), Vec3(0, 0, 0.3)};
  s.scalars["gradient"] = 0.5;
  s.scalars["fines_mass_initial"] = 10;
  return s;
}
}  // namespace

TEST(DetachMargin, CriticalGradientsOfActiveFines) {
  const State s = margin_state();
  const DetachMargin m = detach_margin(s, 0.1, true);
  // fines 0 2 3 4 5 considered; 3 (1 contact) and 5 (none) are not active; 4 has no fluid force
  EXPECT_EQ(m.considered_count, 5);
  EXPECT_EQ(m.active_count, 3);
  EXPECT_EQ(m.zero_force_count, 1);
  EXPECT_DOUBLE_EQ(m.considered_mass, 6.75);
  EXPECT_DOUBLE_EQ(m.active_mass, 6.0);
  ASSERT_EQ(m.rows.size(), 2u);
  // sorted by i_c: particle 2 (0.5 0.1 2.5 / 0.5 = 0.25), then particle 0 (0.5 0.1 2 / 0.025 = 4)
  EXPECT_EQ(m.rows[0].id, 102);
  EXPECT_NEAR(m.rows[0].critical_gradient, 0.25, 1e-12);
  EXPECT_EQ(m.rows[0].contact_count, 4);
  EXPECT_NEAR(m.rows[0].mean_contact_force, 2.5, 1e-12);
  EXPECT_NEAR(m.rows[0].fluid_force, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(m.rows[0].diameter, 0.1);
  EXPECT_DOUBLE_EQ(m.rows[0].cumulative_mass_share, 2.0 / 6.0);
  EXPECT_EQ(m.rows[1].id, 100);
  EXPECT_NEAR(m.rows[1].critical_gradient, 4.0, 1e-12);
  EXPECT_NEAR(m.rows[1].mean_contact_force, 2.0, 1e-12);  // shear force counted: |(1.8, 2.4, 0)| = 3
  EXPECT_DOUBLE_EQ(m.rows[1].cumulative_mass_share, 0.5);  // particle 4 (i_c = inf) holds the rest
  EXPECT_DOUBLE_EQ(m.mass_share_at_or_below(0.2), 0.0);
  EXPECT_DOUBLE_EQ(m.mass_share_at_or_below(1), 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.mass_share_at_or_below(5), 0.5);
  EXPECT_NEAR(m.median_by_mass(), 4.0, 1e-12);
  EXPECT_NEAR(m.median_by_number(), 4.0, 1e-12);  // of 0.25, 4, inf
  // the brief's example: |Fc| 1 and 3 N, |Ff| = 0.02 N at i = 0.5, lambda = 0.1 -> i_c = 5
  State t = s;
  t.particles.fluid_force[0] = Vec3(0.02, 0, 0);
  EXPECT_NEAR(detach_margin(t, 0.1, true).rows[1].critical_gradient, 5.0, 1e-12);
  // i_c is linear in lambda and in the gradient the forces were computed at
  t.scalars["gradient"] = 1.0;
  EXPECT_NEAR(detach_margin(t, 0.2, true).rows[1].critical_gradient, 20.0, 1e-12);
}

TEST(DetachMargin, AllParticlesAndErrors) {
  State s = margin_state();
  const DetachMargin m = detach_margin(s, 0.1, false);
  // the coarse particle 1 joins: i_c = 0.5 0.1 (8/3) / 0.1 = 4/3
  EXPECT_EQ(m.considered_count, 6);
  EXPECT_EQ(m.active_count, 4);
  ASSERT_EQ(m.rows.size(), 3u);
  EXPECT_EQ(m.rows[1].id, 101);
  EXPECT_NEAR(m.rows[1].critical_gradient, 4.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.rows[0].cumulative_mass_share, 2.0 / 16.0);
  EXPECT_DOUBLE_EQ(m.rows[1].cumulative_mass_share, 12.0 / 16.0);
  EXPECT_DOUBLE_EQ(m.rows[2].cumulative_mass_share, 13.0 / 16.0);
  EXPECT_NEAR(m.median_by_mass(), 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.median_by_number(), (4.0 / 3.0 + 4.0) / 2, 1e-12);  // of 0.25, 4/3, 4, inf
  // no active particle: no row, infinite medians
  State r = hand_made(2, {{0, 1}});
  r.particles.fluid_force = {Vec3(1, 0, 0), Vec3(1, 0, 0)};
  r.scalars["gradient"] = 1;
  const DetachMargin e = detach_margin(r, 0.1, false);
  EXPECT_EQ(e.active_count, 0);
  EXPECT_TRUE(e.rows.empty());
  EXPECT_TRUE(std::isinf(e.median_by_mass()));
  EXPECT_TRUE(std::isinf(e.median_by_number()));
  EXPECT_EQ(e.mass_share_at_or_below(1), 0.0);
  // missing inputs are clear errors
  State a = s;
  a.contacts.normal_force.clear();
  EXPECT_THROW(detach_margin(a, 0.1, true), InputError);
  State b = s;
  b.particles.fluid_force.clear();
  EXPECT_THROW(detach_margin(b, 0.1, true), InputError);
  State c = s;
  c.scalars.erase("gradient");
  EXPECT_THROW(detach_margin(c, 0.1, true), InputError);
  c.scalars["gradient"] = 0;
  EXPECT_THROW(detach_margin(c, 0.1, true), InputError);
}

TEST(Export, LegacyVtkLayout) {
  State s = hand_made(4, {{0, 1}});
  s.particles.detached = {0, 1, 0, 0};
  const std::string t = vtk_legacy_text(s);
  std::istringstream in(t);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# vtk DataFile Version 3.0");
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  auto find = [&](const std::string& head) {
    for (size_t k = 0; k < lines.size(); ++k)
      if (lines[k].rfind(head, 0) == 0) return k;
    ADD_FAILURE() << "no line " << head;
    return size_t(0);
  };
  EXPECT_EQ(lines[1], "ASCII");
  EXPECT_EQ(lines[2], "DATASET POLYDATA");
  EXPECT_EQ(lines[find("POINTS")], "POINTS 4 double");
  EXPECT_EQ(lines[find("VERTICES")], "VERTICES 4 8");
  EXPECT_EQ(lines[find("POINT_DATA")], "POINT_DATA 4");
  // every SCALARS block has 4 values after its LOOKUP_TABLE line
  for (const char* name : {"radius", "id", "fine", "detached", "active", "contacts"}) {
    size_t k = find(std::string("SCALARS ") + name + " ");
    EXPECT_EQ(lines[k + 1], "LOOKUP_TABLE default");
    for (size_t j = k + 2; j < k + 6; ++j)
      EXPECT_EQ(lines[j].find_first_not_of("0123456789.e-+"), std::string::npos) << name << ": " << lines[j];
    EXPECT_NE(lines[k + 6].find_first_not_of("0123456789.e-+"), std::string::npos) << name;  // next keyword
  }
  EXPECT_EQ(lines[find("SCALARS id ") + 2], "100");
  EXPECT_EQ(lines[find("SCALARS detached ") + 3], "1");
  EXPECT_EQ(lines[find("SCALARS contacts ") + 2], "1");
  EXPECT_EQ(lines[find("SCALARS contacts ") + 4], "0");
}

// Md_cum_over_M0 counts each detached particle once (issue 9 item 7): particle 101 is detached at
// the first extraction, not eroded, and detached again at the second and third.
TEST(ExtractionTable, DetachedTwiceCountsOnce) {
  State relaxed = hand_made(4, {});
  relaxed.scalars["fines_mass_initial"] = 10.0;
  relaxed.particles.mass = {1, 2, 3, 4};  // ids 100..103
  auto detach_state = [&](std::vector<uint8_t> flags) {
    State d = relaxed;
    d.particles.detached = flags;
    double md = 0;
    for (size_t i = 0; i < flags.size(); ++i) md += flags[i] * d.particles.mass[i];
    d.scalars["detached_mass"] = md;
    return d;
  };
  const State d1 = detach_state({1, 1, 0, 0}), d2 = detach_state({0, 1, 0, 0}), d3 = detach_state({0, 1, 1, 0});
  std::vector<ExtractionRow> rows;
  for (const State* d : {&d1, &d2, &d3}) {
    State r = relaxed;
    r.scalars["detached_mass"] = d->scalars.at("detached_mass");
    rows.push_back(extraction_row(r, d));
  }
  EXPECT_EQ(rows[2].detached_ids, (std::vector<int64_t>{101, 102}));
  auto t = CsvTable::parse(extraction_table_csv(rows), "summary.csv");
  EXPECT_EQ(t.columns(), extraction_table_columns());
  // per extraction: 3, 2, 5 kg detached; distinct ids: {100, 101}, then {100, 101}, then + 102
  EXPECT_DOUBLE_EQ(t.number(0, "Md_over_M0"), 0.3);
  EXPECT_DOUBLE_EQ(t.number(1, "Md_over_M0"), 0.2);
  EXPECT_DOUBLE_EQ(t.number(2, "Md_over_M0"), 0.5);
  EXPECT_DOUBLE_EQ(t.number(0, "Md_cum_over_M0"), 0.3);
  EXPECT_DOUBLE_EQ(t.number(1, "Md_cum_over_M0"), 0.3);  // 101 again: not counted twice
  EXPECT_DOUBLE_EQ(t.number(2, "Md_cum_over_M0"), 0.6);  // + particle 102 (3 kg)
  // a row with detached mass but no ids (no detach state) is refused, not guessed
  rows.push_back(extraction_row(relaxed));
  rows.back().detached_ratio = 0.1;
  EXPECT_THROW(extraction_table_csv(rows), InputError);
}
