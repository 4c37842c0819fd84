#include "dsavoid/io/npy.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

// A .npy file with the given header dictionary and data bytes.
std::string Npy(const std::string& dict, const std::string& data,
                char major = 1) {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = std::string("\x93NUMPY", 6) + major + '\0';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  return bytes + header + data;
}

std::string Doubles(std::initializer_list<double> values) {
  std::string data;
  for (double v : values) {
    char raw[8];
    std::memcpy(raw, &v, 8);
    data.append(raw, 8);
  }
  return data;
}

const char kDict[] =
    "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";

std::string ErrorOf(const std::string& bytes, int d = 3) {
  try {
    ParsePointsNpy(bytes, "p.npy", d);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NpyTest, ReadsRowsAsPointColumns) {
  const Eigen::MatrixXd points =
      ParsePointsNpy(Npy(kDict, Doubles({1, 2, 3, 4, 5, 6})), "p.npy", 3);
  ASSERT_EQ(points.rows(), 3);
  ASSERT_EQ(points.cols(), 2);
  EXPECT_EQ(points(0, 1), 4.0);
  EXPECT_EQ(points(2, 0), 3.0);
  // Keys in any order, double quotes, no trailing comma.
  EXPECT_EQ(ParsePointsNpy(Npy("{\"shape\": (1, 3), 'fortran_order': False, "
                               "'descr': '<f8'}",
                               Doubles({7, 8, 9})),
                           "p.npy", 3)(2, 0),
            9.0);
}

TEST(NpyTest, WritesWhatNumpyReads) {
  Eigen::MatrixXd rows(2, 3);
  rows << 1, 2, 3, 4, 5, 6;
  const std::string bytes = FormatNpy(rows);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_EQ(bytes.size() % 64, 48u);  // 64-byte aligned header, 6 doubles
  EXPECT_EQ(bytes.substr(10, 59),
            "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }");
  EXPECT_EQ(bytes[127], '\n');
  EXPECT_TRUE(ParsePointsNpy(bytes, "x", 3) == rows.transpose());
}

TEST(NpyTest, FieldTableColumnsAsTheCsv) {
  Eigen::MatrixXd x(2, 1), f(2, 1), v(2, 1);
  x << 1, 2;
  f << 3, 4;
  v << 5, 6;
  Eigen::VectorXd gamma(1);
  gamma << 7;
  const Eigen::MatrixXd table =
      ParsePointsNpy(FormatFieldNpy(x, f, v, gamma), "x", 7);
  EXPECT_EQ(table.col(0).transpose(),
            Eigen::RowVectorXd::LinSpaced(7, 1.0, 7.0));
  EXPECT_THROW(FormatFieldNpy(x, f, v, Eigen::VectorXd(2)),
               std::invalid_argument);
}

TEST(NpyTest, StrictReader) {
  const std::string data = Doubles({1, 2, 3, 4, 5, 6});
  EXPECT_EQ(ErrorOf("x1,x2,x3\n1,2,3\n"),
            "p.npy: (file): not a NumPy .npy file (no \\x93NUMPY magic)");
  EXPECT_EQ(ErrorOf(Npy(kDict, data, 2)),
            "p.npy: (file): unsupported .npy version 2.0 (1.0 only)");
  EXPECT_EQ(ErrorOf(Npy(kDict, data).substr(0, 30)),
            "p.npy: (file): truncated header");
  EXPECT_EQ(
      ErrorOf(Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3)}",
                  data)),
      "p.npy: header: dtype must be '<f8' (little-endian float64), got "
      "'<f4'");
  EXPECT_EQ(
      ErrorOf(Npy("{'descr': '>f8', 'fortran_order': False, 'shape': (2, 3)}",
                  data)),
      "p.npy: header: dtype must be '<f8' (little-endian float64), got "
      "'>f8'");
  EXPECT_EQ(
      ErrorOf(Npy("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3)}",
                  data)),
      "p.npy: header: fortran_order must be False (C order)");
  EXPECT_EQ(ErrorOf(Npy(kDict, data), 2),
            "p.npy: header: shape must be (N, 2) with N >= 1, got (2, 3)");
  EXPECT_EQ(
      ErrorOf(
          Npy("{'descr': '<f8', 'fortran_order': False, 'shape': (6,)}", data)),
      "p.npy: header: shape must be (N, 3) with N >= 1, got (6,)");
  EXPECT_EQ(
      ErrorOf(
          Npy("{'descr': '<f8', 'fortran_order': False, 'shape': (0, 3)}", "")),
      "p.npy: header: shape must be (N, 3) with N >= 1, got (0, 3)");
  EXPECT_EQ(ErrorOf(Npy(kDict, data.substr(0, 40))),
            "p.npy: (file): truncated: shape (2, 3) needs 48 data bytes, got "
            "40");
  EXPECT_EQ(ErrorOf(Npy(kDict, data + "x")),
            "p.npy: (file): trailing bytes: shape (2, 3) needs 48 data "
            "bytes, got 49");
  EXPECT_EQ(ErrorOf(Npy("{'descr': '<f8', 'shape': (2, 3)}", data)),
            "p.npy: header: needs the keys 'descr', 'fortran_order' and "
            "'shape'");
  EXPECT_EQ(ErrorOf(Npy("{'descr': '<f8', 'extra': 1}", data)),
            "p.npy: header: unexpected key 'extra'");
  EXPECT_EQ(ErrorOf(Npy("{'descr': '<f8', 'fortran_order': False, "
                        "'shape': (a, 3)}",
                        data)),
            "p.npy: header: shape must be a tuple of integers");
  EXPECT_EQ(ErrorOf(Npy("{'descr': '<f8'", data)),
            "p.npy: header: expected '}'");
  EXPECT_EQ(ErrorOf(Npy(kDict, Doubles({1, 2, 3, 4, std::nan(""), 6}))),
            "p.npy: row 2, column 2: x2 must be a finite number, got nan");
  EXPECT_EQ(
      ErrorOf(Npy(kDict, Doubles({1, 2, 3, 4, 5,
                                  -std::numeric_limits<double>::infinity()}))),
      "p.npy: row 2, column 3: x3 must be a finite number, got -inf");
}

TEST(NpyTest, ReadsFiles) {
  testing::TempDir dir;
  Eigen::MatrixXd rows(1, 2);
  rows << 1.5, -2.5;
  const std::string path = dir.Write("p.npy", FormatNpy(rows));
  EXPECT_EQ(ReadPointsNpy(path, 2)(1, 0), -2.5);
  const std::string missing = dir.File("none.npy");
  try {
    ReadPointsNpy(missing, 2);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              missing + ": (file): cannot read: No such file or directory");
  }
}

// The file reader reads the data straight into the matrix, past a head
// buffer of at most 64 KiB + 10 bytes: the same answers and errors as the
// in-memory parser, for files smaller and larger than that buffer.
TEST(NpyTest, FileReaderAgreesWithTheParser) {
  testing::TempDir dir;
  for (const Eigen::Index n : {Eigen::Index{3}, Eigen::Index{20000}}) {
    const Eigen::MatrixXd rows = Eigen::MatrixXd::Random(n, 3);
    const std::string bytes = FormatNpy(rows);
    const std::string path = dir.Write("big.npy", bytes);
    EXPECT_EQ(ReadPointsNpy(path, 3), rows.transpose()) << n;
    for (const std::string& bad :
         {bytes.substr(0, bytes.size() - 8), bytes + "x", bytes.substr(0, 9),
          std::string()}) {
      dir.Write("bad.npy", bad);
      std::string parsed, read;
      try {
        ParsePointsNpy(bad, dir.File("bad.npy"), 3);
      } catch (const InputError& e) {
        parsed = e.what();
      }
      try {
        ReadPointsNpy(dir.File("bad.npy"), 3);
      } catch (const InputError& e) {
        read = e.what();
      }
      EXPECT_FALSE(parsed.empty());
      EXPECT_EQ(read, parsed);
    }
  }
  EXPECT_THROW(ReadPointsNpy(dir.path(), 3), InputError);  // a directory
}

TEST(NpyTest, HeaderAlignsTheData) {
  for (const Eigen::Index rows :
       {Eigen::Index{0}, Eigen::Index{7}, Eigen::Index{123456789}}) {
    const std::string header = NpyHeader(rows, 10);
    EXPECT_EQ(header.size() % 64, 0u);
    EXPECT_EQ(header.back(), '\n');
  }
  EXPECT_THROW(NpyHeader(-1, 2), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
