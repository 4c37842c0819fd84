#include "dsavoid/io/csv.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

std::string ErrorOf(const std::string& text, int d) {
  try {
    ParsePointsCsv(text, "p.csv", d);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PointsCsvTest, ReadsPointsAsColumns) {
  const Eigen::MatrixXd points =
      ParsePointsCsv("x1,x2\n1,2\n-3.5,4e-1\n", "p.csv", 2);
  ASSERT_EQ(points.rows(), 2);
  ASSERT_EQ(points.cols(), 2);
  EXPECT_EQ(points(0, 0), 1.0);
  EXPECT_EQ(points(1, 0), 2.0);
  EXPECT_EQ(points(0, 1), -3.5);
  EXPECT_EQ(points(1, 1), 0.4);
}

TEST(PointsCsvTest, ToleratesBomCrlfSpacesAndBlankLines) {
  const Eigen::MatrixXd points = ParsePointsCsv(
      "\xEF\xBB\xBFx1, x2, x3\r\n\r\n 1 , 2,3\r\n4,5,+6\r\n\n", "p.csv", 3);
  ASSERT_EQ(points.cols(), 2);
  EXPECT_EQ(points(2, 1), 6.0);
}

TEST(PointsCsvTest, Errors) {
  EXPECT_EQ(ErrorOf("", 2),
            "p.csv: (file): empty, expected the header 'x1,x2' and one point "
            "per line");
  EXPECT_EQ(ErrorOf("\n\n", 2),
            "p.csv: (file): empty, expected the header 'x1,x2' and one point "
            "per line");
  EXPECT_EQ(ErrorOf("x1,x2\n", 2),
            "p.csv: (file): no points after the header 'x1,x2'");
  EXPECT_EQ(ErrorOf("x,y\n1,2\n", 2),
            "p.csv: line 1: header must be 'x1,x2', got 'x,y'");
  EXPECT_EQ(ErrorOf("x1,x2,x3\n1,2,3\n", 2),
            "p.csv: line 1: header must be 'x1,x2', got 'x1,x2,x3'");
  EXPECT_EQ(ErrorOf("1,2\n3,4\n", 2),
            "p.csv: line 1: header must be 'x1,x2', got '1,2'");
  // Bytes outside printable ASCII are shown escaped (one readable line).
  EXPECT_EQ(ErrorOf("x\x01\xfe\n1,2\n", 2),
            "p.csv: line 1: header must be 'x1,x2', got 'x\\x01\\xfe'");
  EXPECT_EQ(ErrorOf("x1,x2\n1,2\n3\n", 2),
            "p.csv: line 3: expected 2 values (x1,x2), got 1");
  EXPECT_EQ(ErrorOf("x1,x2\n1,2,3\n", 2),
            "p.csv: line 2: expected 2 values (x1,x2), got 3");
  EXPECT_EQ(ErrorOf("x1,x2\n1,\n", 2),
            "p.csv: line 2, column 2: x2 must be a finite number, got ''");
  EXPECT_EQ(ErrorOf("x1,x2\n1,abc\n", 2),
            "p.csv: line 2, column 2: x2 must be a finite number, got 'abc'");
  EXPECT_EQ(ErrorOf("x1,x2\nnan,1\n", 2),
            "p.csv: line 2, column 1: x1 must be a finite number, got 'nan'");
  EXPECT_EQ(ErrorOf("x1,x2\n1,inf\n", 2),
            "p.csv: line 2, column 2: x2 must be a finite number, got 'inf'");
  EXPECT_EQ(ErrorOf("x1,x2\n1,1e400\n", 2),
            "p.csv: line 2, column 2: x2 must be a finite number, got "
            "'1e400'");
  EXPECT_EQ(ErrorOf("x1,x2\n\"1\",2\n", 2),
            "p.csv: line 2, column 1: x1 must be a finite number, got '\"1\"'");
  EXPECT_EQ(ErrorOf(std::string("x1,x2\n1,2\0\n", 11), 2),
            "p.csv: line 2: contains a NUL byte (not a text CSV file)");
}

// A file of many chunks (1 << 18 bytes each): values in order, and the
// line number of an error far into the file.
TEST(PointsCsvTest, LargeFilesParseInOrderAndNameTheFirstBadLine) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  const int n = 60000;
  Eigen::MatrixXd expected(3, n);
  std::string text = "x1,x2,x3\n";
  char buffer[32];
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < 3; ++i) {
      expected(i, j) = u(rng);
      std::snprintf(buffer, sizeof(buffer), "%.17g", expected(i, j));
      text += (i == 0 ? "" : ",") + std::string(buffer);
    }
    text += j % 1000 == 0 ? "\r\n\n" : "\n";
  }
  ASSERT_GT(text.size(), size_t{4} << 18);
  const Eigen::MatrixXd points = ParsePointsCsv(text, "p.csv", 3);
  ASSERT_EQ(points.cols(), n);
  EXPECT_TRUE(points == expected);
  // Inserts `row` after the line that holds byte `near`; returns its line.
  const auto insert_row = [](std::string* csv, size_t near,
                             const std::string& row) {
    const size_t at = csv->find('\n', near) + 1;
    csv->insert(at, row);
    return 1 +
           static_cast<int>(std::count(csv->begin(), csv->begin() + at, '\n'));
  };
  std::string bad = text;
  const int late = insert_row(&bad, bad.size() * 3 / 4, "1,2\n");
  EXPECT_EQ(ErrorOf(bad, 3), "p.csv: line " + std::to_string(late) +
                                 ": expected 3 values (x1,x2,x3), got 2");
  // Two errors in different chunks: the first in the file is reported.
  const int early = insert_row(&bad, bad.size() / 3, "1,2,x\n");
  EXPECT_EQ(ErrorOf(bad, 3), "p.csv: line " + std::to_string(early) +
                                 ", column 3: x3 must be a finite number, "
                                 "got 'x'");
}

TEST(PointsCsvTest, ReadsFiles) {
  testing::TempDir dir;
  const std::string path = dir.Write("p.csv", "x1,x2\n1,2\n");
  EXPECT_EQ(ReadPointsCsv(path, 2).cols(), 1);
  const std::string missing = dir.File("none.csv");
  try {
    ReadPointsCsv(missing, 2);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              missing + ": (file): cannot read: No such file or directory");
  }
}

TEST(FormatCsvTest, SeventeenDigits) {
  Eigen::MatrixXd rows(2, 2);
  rows << 0.1, -2, 1.0 / 3.0, std::numeric_limits<double>::infinity();
  EXPECT_EQ(FormatCsv({"a", "b"}, rows),
            "a,b\n0.10000000000000001,-2\n0.33333333333333331,inf\n");
  EXPECT_THROW(FormatCsv({"a"}, rows), std::invalid_argument);
  EXPECT_EQ(NumberedColumns("v", 3),
            (std::vector<std::string>{"v1", "v2", "v3"}));
}

TEST(FormatFieldCsvTest, ShortestDigitsReadBackExactly) {
  Eigen::MatrixXd x(1, 4), f(1, 4), v(1, 4);
  x << 0.1, 1.0 / 3.0, 1e-7, -0.0;
  f << 1e21, 123456.789, -2.5, std::numeric_limits<double>::infinity();
  v << 5e-324, std::numeric_limits<double>::max(), -1e300, 0.3;
  Eigen::VectorXd gamma(4);
  gamma << 1, 2, 3, std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FormatFieldCsv(x, f, v, gamma),
            "x1,f1,v1,gamma_min\n"
            "0.1,1e+21,5e-324,1\n"
            "0.3333333333333333,123456.789,1.7976931348623157e+308,2\n"
            "1e-07,-2.5,-1e+300,3\n"
            "0,inf,0.3,nan\n");
  // Random doubles of every magnitude: written and read back bit for bit.
  std::mt19937_64 rng(8);
  const int n = 20000;
  Eigen::MatrixXd points(2, n), nominal(2, n), modulated(2, n);
  Eigen::VectorXd gamma_min(n);
  for (Eigen::MatrixXd* m : {&points, &nominal, &modulated}) {
    for (Eigen::Index i = 0; i < m->size(); ++i) {
      double value;
      do {
        const uint64_t bits = rng();
        std::memcpy(&value, &bits, sizeof(value));
      } while (!std::isfinite(value));
      m->data()[i] = value == 0.0 ? 0.0 : value;
    }
  }
  gamma_min.setLinSpaced(n, 1.0, 1e6);
  const std::string csv = FormatFieldCsv(points, nominal, modulated, gamma_min);
  // Read back through the points reader: x1, x2 and f1, f2 as points.
  std::string first_columns = "x1,x2\n";
  std::string next_columns = "x1,x2\n";
  size_t pos = csv.find('\n') + 1;
  while (pos < csv.size()) {
    const size_t end = csv.find('\n', pos);
    const std::string row = csv.substr(pos, end - pos);
    size_t c1 = row.find(',');
    size_t c2 = row.find(',', c1 + 1);
    size_t c3 = row.find(',', c2 + 1);
    size_t c4 = row.find(',', c3 + 1);
    first_columns += row.substr(0, c2) + "\n";
    next_columns += row.substr(c2 + 1, c4 - c2 - 1) + "\n";
    pos = end + 1;
  }
  EXPECT_TRUE(ParsePointsCsv(first_columns, "x", 2) == points);
  EXPECT_TRUE(ParsePointsCsv(next_columns, "f", 2) == nominal);
}

TEST(FormatFieldCsvTest, HeaderAndRows) {
  Eigen::MatrixXd x(2, 1), f(2, 1), v(2, 1);
  x << 1, 2;
  f << 3, 4;
  v << 5, 6;
  Eigen::VectorXd gamma(1);
  gamma << 7;
  EXPECT_EQ(FormatFieldCsv(x, f, v, gamma),
            "x1,x2,f1,f2,v1,v2,gamma_min\n1,2,3,4,5,6,7\n");
  try {
    FormatFieldCsv(x, f, v, Eigen::VectorXd(2));
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "FormatFieldCsv: points, nominal, modulated must be d x N "
                 "and gamma_min N");
  }
}

// The streaming writer gives FormatFieldCsv's bytes, over many chunks of
// rows (1024 rows each, more chunks than the ring has buffers), to a file.
TEST(WriteFieldCsvTest, SameBytesAsFormatFieldCsv) {
  const Eigen::Index n = 5000;
  const Eigen::MatrixXd points = Eigen::MatrixXd::Random(3, n);
  const Eigen::MatrixXd nominal = Eigen::MatrixXd::Random(3, n);
  const Eigen::MatrixXd modulated = Eigen::MatrixXd::Random(3, n);
  const Eigen::VectorXd gamma = Eigen::VectorXd::Random(n).cwiseAbs();
  testing::TempDir dir;
  AtomicFile out(dir.File("v.csv"));
  WriteFieldCsv(out, points, nominal, modulated, gamma);
  out.Commit();
  EXPECT_EQ(testing::ReadAll(dir.File("v.csv")),
            FormatFieldCsv(points, nominal, modulated, gamma));
  AtomicFile bad(dir.File("w.csv"));
  EXPECT_THROW(
      WriteFieldCsv(bad, points, nominal, modulated, Eigen::VectorXd(2)),
      std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
