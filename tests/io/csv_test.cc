#include "dsavoid/io/csv.h"

#include <limits>
#include <string>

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

}  // namespace
}  // namespace dsavoid
