// The named-column CSV reader (lib/csv_table.h): columns by name, strict numbers, and errors that
// name the file, the row and the column.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "csv_table.h"
#include "errors.h"

using namespace suff;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(CsvTable, ColumnsByName) {
  auto t = CsvTable::parse("label,gradient,Me\nNE,0,0.25\ni = 1.5,1.5,-2e-3\n", "s.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.columns().size(), 3u);
  EXPECT_EQ(t.index("Me"), 2u);
  EXPECT_TRUE(t.has("gradient"));
  EXPECT_FALSE(t.has("gradients"));
  EXPECT_EQ(t.text(1, "label"), "i = 1.5");
  EXPECT_DOUBLE_EQ(t.number(0, "Me"), 0.25);
  EXPECT_DOUBLE_EQ(t.number(1, "Me"), -2e-3);
  EXPECT_EQ(t.numbers("gradient"), (std::vector<double>{0, 1.5}));
}

TEST(CsvTable, CrLfAndInfinity) {
  auto t = CsvTable::parse("a,b\r\n1,inf\r\n2,-inf\r\n", "w.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_TRUE(std::isinf(t.number(0, "b")));
  EXPECT_LT(t.number(1, "b"), 0);
  EXPECT_EQ(t.text(1, "a"), "2");
}

TEST(CsvTable, MissingColumnNamesFileAndColumn) {
  auto t = CsvTable::parse("a,b\n1,2\n", "runs/x/summary.csv");
  auto m = message_of([&] { t.number(0, "Mea_cum_over_M0"); });
  EXPECT_NE(m.find("runs/x/summary.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("no column Mea_cum_over_M0"), std::string::npos) << m;
  EXPECT_NE(m.find("columns: a, b"), std::string::npos) << m;
}

TEST(CsvTable, GarbageNumberNamesFileRowAndColumn) {
  auto t = CsvTable::parse("a,b\n1,2\n3,4x\n5,\n6,nan\n7, 8\n", "f.csv");
  EXPECT_DOUBLE_EQ(t.number(0, "b"), 2);
  auto m = message_of([&] { t.number(1, "b"); });
  EXPECT_NE(m.find("f.csv: row 2, column b: not a number: '4x'"), std::string::npos) << m;
  EXPECT_NE(message_of([&] { t.number(2, "b"); }).find("row 3"), std::string::npos);
  EXPECT_TRUE(t.blank(2, "b"));
  EXPECT_NE(message_of([&] { t.number(3, "b"); }).find("'nan'"), std::string::npos);
  EXPECT_NE(message_of([&] { t.number(4, "b"); }).find("' 8'"), std::string::npos);
  EXPECT_NE(message_of([&] { t.numbers("b"); }).find("row 2"), std::string::npos);
  EXPECT_NE(message_of([&] { t.number(9, "a"); }).find("no row 10"), std::string::npos);
}

TEST(CsvTable, StrictNumbers) {
  double v = 0;
  EXPECT_TRUE(parse_number("1.5e-3", v));
  EXPECT_DOUBLE_EQ(v, 1.5e-3);
  EXPECT_TRUE(parse_number("-7", v));
  for (const char* bad : {"", "0x10", "1e999", "abc", "1,5", "1.5 ", "nan", "inf0", "--1"})
    EXPECT_FALSE(parse_number(bad, v)) << bad;
}

TEST(CsvTable, MalformedFiles) {
  EXPECT_NE(message_of([] { CsvTable::parse("", "e.csv"); }).find("e.csv: empty CSV file"), std::string::npos);
  EXPECT_NE(message_of([] { CsvTable::parse("a,b\n1,2,3\n", "r.csv"); }).find("r.csv: row 1 has 3 cells, the header 2"),
            std::string::npos);
  EXPECT_NE(message_of([] { CsvTable::parse("a,a\n", "d.csv"); }).find("appears twice"), std::string::npos);
  EXPECT_NE(message_of([] { CsvTable::parse("a\n1\n\n2\n", "b.csv"); }).find("row 2 is blank"), std::string::npos);
  EXPECT_NE(message_of([] { CsvTable::read("/nonexistent/x.csv"); }).find("/nonexistent/x.csv: cannot open"),
            std::string::npos);
}
