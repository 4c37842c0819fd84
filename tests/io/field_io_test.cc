#include "dsavoid/io/field_io.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/npy.h"

namespace dsavoid {
namespace {

// The message `read` throws (InputError), or "" if it does not.
template <typename Read>
std::string ErrorOf(const Read& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// n points of dimension d, 17 digits, with blank lines, CRLF ends and
// spaces sprinkled in (seed 3): a file of many parsing chunks.
std::string PointsCsv(int d, int n, Eigen::MatrixXd* points) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-6.0, 6.0);
  points->resize(d, n);
  std::string text = "x1";
  for (int i = 2; i <= d; ++i) text += ",x" + std::to_string(i);
  text += "\n";
  char cell[40];
  for (int j = 0; j < n; ++j) {
    if (j % 97 == 0) text += "\n";
    if (j % 1001 == 0) text += "  \r\n";
    for (int i = 0; i < d; ++i) {
      (*points)(i, j) = value(rng);
      std::snprintf(cell, sizeof(cell), "%.17g", (*points)(i, j));
      text += (i == 0 ? "" : ",") + std::string(j % 13 == 0 ? " " : "") + cell;
    }
    text += j % 7 == 0 ? "\r\n" : "\n";
  }
  return text;
}

// The field CSV of a table, formatted one number at a time with
// std::to_chars (shortest, -0 as 0): the reference of the parallel writer.
std::string SerialCsv(const FieldTable& table) {
  const int d = table.dimension();
  std::string text;
  for (const char* prefix : {"x", "f", "v"}) {
    for (int i = 1; i <= d; ++i) {
      text += std::string(text.empty() ? "" : ",") + prefix + std::to_string(i);
    }
  }
  text += ",gamma_min\n";
  char number[40];
  for (Eigen::Index j = 0; j < table.size(); ++j) {
    for (Eigen::Index c = 0; c < table.stride(); ++c) {
      const double value = table.data()[j * table.stride() + c] + 0.0;
      text.append(number, std::to_chars(number, number + 40, value).ptr);
      text += c + 1 < table.stride() ? ',' : '\n';
    }
  }
  return text;
}

TEST(FieldTableTest, LayoutAndMoves) {
  FieldTable table(3, 4);
  EXPECT_EQ(table.dimension(), 3);
  EXPECT_EQ(table.size(), 4);
  EXPECT_EQ(table.stride(), 10);
  for (int k = 0; k < 40; ++k) table.data()[k] = k;
  EXPECT_EQ(table.points()(2, 1), 12.0);  // x3 of point 2
  EXPECT_EQ(table.row(3)[10], 13.0);      // f1 of point 2
  table.Shrink(2);
  EXPECT_EQ(table.points().cols(), 2);
  EXPECT_THROW(table.Shrink(3), std::invalid_argument);
  EXPECT_THROW(table.Shrink(-1), std::invalid_argument);
  FieldTable moved(std::move(table));
  EXPECT_EQ(moved.size(), 2);
  EXPECT_EQ(moved.points()(0, 1), 10.0);
  EXPECT_EQ(table.data(), nullptr);  // NOLINT(bugprone-use-after-move)
  EXPECT_THROW(FieldTable(0, 1), std::invalid_argument);
  EXPECT_THROW(FieldTable(2, -1), std::invalid_argument);
  EXPECT_EQ(FieldTable(2, 0).size(), 0);
}

TEST(FieldTableTest, LargeTablesAreWholeAndAligned) {
  // 100,000 points of 7 doubles: 5.6 MB, in huge-page-aligned memory.
  FieldTable table(2, 100000);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(table.data()) % (2 << 20), 0u);
  const Eigen::Index count = table.size() * table.stride();
  for (Eigen::Index k = 0; k < count; ++k) table.data()[k] = double(k);
  EXPECT_EQ(table.data()[count - 1], double(count - 1));
}

TEST(ReadFieldPointsCsvTest, SamePointsAndErrorsAsReadPointsCsv) {
  testing::TempDir dir;
  Eigen::MatrixXd expected;
  // About 1.6 MB: seven parsing chunks, blank lines in most of them.
  const std::string text = PointsCsv(3, 30000, &expected);
  const std::string path = dir.Write("p.csv", text);
  const FieldTable table = ReadFieldPointsCsv(path, 3);
  ASSERT_EQ(table.size(), 30000);
  EXPECT_TRUE(table.points() == expected);
  EXPECT_TRUE(table.points() == ReadPointsCsv(path, 3));

  // Errors: the same message as ReadPointsCsv, the first bad line named.
  std::string bad = text;
  bad.replace(bad.rfind('\n', bad.size() - 2) + 1, 1, "x");  // last line
  bad.replace(bad.find('\n', bad.size() / 2) + 1, 1, "?");   // middle line
  for (const std::string& broken :
       {bad, std::string(""), std::string("x1,x2,x3\n"),
        std::string("x1,x2\n1,2\n"), std::string("x1,x2,x3\n1,2\n"),
        std::string("x1,x2,x3\n1,2,inf\n"),
        std::string("x1,x2,x3\n1,2,3\0\n", 16)}) {
    const std::string file = dir.Write("bad.csv", broken);
    const std::string message = ErrorOf([&] { ReadPointsCsv(file, 3); });
    ASSERT_NE(message, "") << broken.substr(0, 40);
    EXPECT_EQ(ErrorOf([&] { ReadFieldPointsCsv(file, 3); }), message);
  }
  EXPECT_NE(ErrorOf([&] { ReadFieldPointsCsv(dir.File("missing.csv"), 3); }),
            "");
  EXPECT_EQ(ErrorOf([&] { ReadFieldPointsCsv(dir.path(), 3); }),
            ErrorOf([&] { ReadPointsCsv(dir.path(), 3); }));
  EXPECT_THROW(ReadFieldPointsCsv(path, 0), std::invalid_argument);
}

TEST(ReadFieldPointsNpyTest, SamePointsAndErrorsAsReadPointsNpy) {
  testing::TempDir dir;
  for (const Eigen::Index n : {1, 2, 3, 50000}) {
    const Eigen::MatrixXd rows = Eigen::MatrixXd::Random(n, 3);
    const std::string path = dir.Write("p.npy", FormatNpy(rows));
    const FieldTable table = ReadFieldPointsNpy(path, 3);
    ASSERT_EQ(table.size(), n);
    EXPECT_TRUE(table.points() == rows.transpose()) << n;
  }
  Eigen::MatrixXd rows = Eigen::MatrixXd::Random(1000, 3);
  rows(700, 2) = -std::numeric_limits<double>::infinity();
  const std::string bad = dir.Write("bad.npy", FormatNpy(rows));
  const std::string message = ErrorOf([&] { ReadPointsNpy(bad, 3); });
  EXPECT_EQ(message, bad +
                         ": row 701, column 3: x3 must be a finite number, "
                         "got -inf");
  EXPECT_EQ(ErrorOf([&] { ReadFieldPointsNpy(bad, 3); }), message);
  const std::string csv = dir.Write("p.csv", "x1,x2,x3\n1,2,3\n");
  EXPECT_EQ(ErrorOf([&] { ReadFieldPointsNpy(csv, 3); }),
            ErrorOf([&] { ReadPointsNpy(csv, 3); }));
  EXPECT_EQ(ErrorOf([&] { ReadFieldPointsNpy(bad, 2); }),
            ErrorOf([&] { ReadPointsNpy(bad, 2); }));
}

TEST(WriteFieldTableTest, CsvAndNpyBytes) {
  testing::TempDir dir;
  // More chunks (1024 rows) than the writer's ring of buffers, and the
  // special values.
  FieldTable table(3, 20000);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  const Eigen::Index count = table.size() * table.stride();
  for (Eigen::Index k = 0; k < count; ++k) table.data()[k] = value(rng);
  table.data()[1] = -0.0;
  table.data()[2] = std::numeric_limits<double>::infinity();
  table.data()[3] = std::nan("");
  table.data()[4] = 1e-7;
  table.data()[5] = 0.1;
  AtomicFile csv(dir.File("v.csv"));
  WriteFieldTableCsv(csv, table);
  csv.Commit();
  const std::string text = testing::ReadAll(dir.File("v.csv"));
  EXPECT_EQ(text, SerialCsv(table));
  EXPECT_EQ(text.substr(text.find(',', 37), 21), ",0,inf,nan,1e-07,0.1,");

  // The .npy writer: FormatFieldNpy's bytes of the same columns.
  const Eigen::Map<const Eigen::MatrixXd> all(table.data(), 10, table.size());
  AtomicFile npy(dir.File("v.npy"));
  WriteFieldTableNpy(npy, table);
  npy.Commit();
  EXPECT_EQ(testing::ReadAll(dir.File("v.npy")),
            FormatFieldNpy(all.topRows(3), all.middleRows(3, 3),
                           all.middleRows(6, 3), all.row(9).transpose()));
}

TEST(WriteFieldTableTest, EmptyTableIsTheHeader) {
  testing::TempDir dir;
  AtomicFile csv(dir.File("v.csv"));
  WriteFieldTableCsv(csv, FieldTable(1, 0));
  csv.Commit();
  EXPECT_EQ(testing::ReadAll(dir.File("v.csv")), "x1,f1,v1,gamma_min\n");
}

}  // namespace
}  // namespace dsavoid
