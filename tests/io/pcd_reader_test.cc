#include "dsavoid/io/pcd_reader.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cloud_test_util.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/lzf.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::TempDir;
using testing_util::Put;

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

// A PCD header, one member per line; an empty member omits its line. Line
// numbers: comment 1, VERSION 2, FIELDS 3, SIZE 4, TYPE 5, COUNT 6, WIDTH 7,
// HEIGHT 8, VIEWPOINT 9, POINTS 10, DATA 11.
struct Header {
  std::string version = "VERSION 0.7";
  std::string fields = "FIELDS x y z";
  std::string size = "SIZE 4 4 4";
  std::string type = "TYPE F F F";
  std::string count = "COUNT 1 1 1";
  std::string width = "WIDTH 2";
  std::string height = "HEIGHT 1";
  std::string viewpoint = "VIEWPOINT 0 0 0 1 0 0 0";
  std::string points = "POINTS 2";
  std::string data = "DATA ascii";

  std::string Text() const {
    std::string out = "# .PCD v0.7 - Point Cloud Data file format\n";
    for (const std::string* line :
         {&version, &fields, &size, &type, &count, &width, &height, &viewpoint,
          &points, &data}) {
      if (!line->empty()) out += *line + "\n";
    }
    return out;
  }
};

Header Binary(int points) {
  Header h;
  h.width = "WIDTH " + std::to_string(points);
  h.points = "POINTS " + std::to_string(points);
  h.data = "DATA binary";
  return h;
}

// Row-major float xyz records.
std::string FloatRows(const std::vector<Eigen::Vector3f>& points) {
  std::string out;
  for (const Eigen::Vector3f& p : points) {
    for (int a = 0; a < 3; ++a) Put(p[a], &out);
  }
  return out;
}

// An LZF stream made of literal runs only (valid LZF, no compression).
std::string LiteralLzf(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(raw, i, n);
  }
  return out;
}

// The binary_compressed body: sizes then the stream.
std::string CompressedBody(const std::string& lzf, std::uint32_t uncompressed) {
  std::string out;
  Put(static_cast<std::uint32_t>(lzf.size()), &out);
  Put(uncompressed, &out);
  return out + lzf;
}

class PcdReaderTest : public ::testing::Test {
 protected:
  struct Failure {
    std::string where;
    std::string problem;
  };

  // Writes `bytes` to a file, reads it, and returns the CloudError parts.
  Failure ErrorOf(const std::string& bytes,
                  const CloudReadOptions& options = {}) {
    const std::string path = dir_.Write("bad.pcd", bytes);
    try {
      ReadPcd(path, options);
    } catch (const CloudError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(std::string(e.what()),
                path + ": " + e.field() + ": " + e.problem());
      return {e.field(), e.problem()};
    }
    ADD_FAILURE() << "no CloudError for:\n" << bytes.substr(0, 400);
    return {};
  }

  PointCloud Read(const std::string& bytes) {
    return ReadPcd(dir_.Write("good.pcd", bytes));
  }

  TempDir dir_;
};

// --- Whole-file problems -----------------------------------------------

TEST_F(PcdReaderTest, NonexistentPath) {
  const std::string path = dir_.File("missing.pcd");
  EXPECT_THAT([&] { ReadPcd(path); },
              ::testing::ThrowsMessage<CloudError>(
                  path + ": (file): expected an existing regular file, found "
                         "No such file or directory"));
}

TEST_F(PcdReaderTest, DirectoryInsteadOfFile) {
  const std::string path = dir_.path();
  EXPECT_THAT([&] { ReadPcd(path); },
              ::testing::ThrowsMessage<CloudError>(
                  path + ": (file): expected a regular file, found a "
                         "directory"));
}

TEST_F(PcdReaderTest, DeviceInsteadOfFile) {
  // /dev/zero never ends: it must be refused, not read.
  if (!std::filesystem::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  EXPECT_THAT([] { ReadPcd("/dev/zero"); },
              ::testing::ThrowsMessage<CloudError>(HasSubstr(
                  "expected a regular file, found a device, pipe or socket")));
}

TEST_F(PcdReaderTest, EmptyFile) {
  const Failure f = ErrorOf("");
  EXPECT_EQ(f.where, "(file)");
  EXPECT_EQ(f.problem, "expected a PCD header, found an empty file");
}

TEST_F(PcdReaderTest, TruncatedHeader) {
  std::string text = Header().Text();
  text.resize(text.find("POINTS"));
  const Failure f = ErrorOf(text);
  EXPECT_EQ(f.where, "line 10");
  EXPECT_EQ(f.problem,
            "expected a PCD header ending with a DATA line, found the end of "
            "the file");
}

TEST_F(PcdReaderTest, NotAPcdFile) {
  std::string bytes = "\x89PNG\r\n\x1a\n";
  bytes += std::string(20, '\0');
  const Failure f = ErrorOf(bytes);
  EXPECT_EQ(f.where, "line 1");
  EXPECT_THAT(f.problem, StartsWith("expected a PCD header keyword"));
  EXPECT_THAT(f.problem, HasSubstr("found '\\x89PNG'"));
}

// --- Header keywords ------------------------------------------------------

TEST_F(PcdReaderTest, DataWithoutToken) {
  Header h;
  h.data = "DATA";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 11 (DATA)");
  EXPECT_EQ(f.problem,
            "expected one of ascii, binary or binary_compressed, found "
            "nothing");
}

TEST_F(PcdReaderTest, DataUnknownEncoding) {
  Header h;
  h.data = "DATA binary_lzma";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 11 (DATA)");
  EXPECT_EQ(f.problem,
            "expected ascii, binary or binary_compressed, found "
            "'binary_lzma'");
}

TEST_F(PcdReaderTest, PointsNegative) {
  Header h;
  h.points = "POINTS -1";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 10 (POINTS)");
  EXPECT_EQ(f.problem, "expected a non-negative integer, found '-1'");
}

TEST_F(PcdReaderTest, PointsInScientificNotation) {
  Header h;
  h.points = "POINTS 4e12";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 10 (POINTS)");
  EXPECT_EQ(f.problem, "expected a non-negative integer, found '4e12'");
}

TEST_F(PcdReaderTest, NonIntegerWidthAndHeight) {
  Header h;
  h.width = "WIDTH 2.5";
  Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 7 (WIDTH)");
  EXPECT_EQ(f.problem, "expected a non-negative integer, found '2.5'");
  h = Header();
  h.height = "HEIGHT";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 8 (HEIGHT)");
  EXPECT_EQ(f.problem, "expected one non-negative integer, found nothing");
  h = Header();
  h.height = "HEIGHT 99999999999999999999999";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.problem,
            "expected a non-negative integer, found "
            "'99999999999999999999999'");
}

TEST_F(PcdReaderTest, PointsDisagreeWithWidthTimesHeight) {
  Header h;
  h.points = "POINTS 3";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 10 (POINTS)");
  EXPECT_EQ(f.problem, "expected WIDTH x HEIGHT = 2 x 1 = 2, found 3");
}

TEST_F(PcdReaderTest, WidthTimesHeightOverflowing32Bits) {
  // PCL multiplies in 32 bits: 65536 x 65536 wraps to 0.
  Header h;
  h.width = "WIDTH 65536";
  h.height = "HEIGHT 65536";
  h.points = "POINTS 0";
  Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 10 (POINTS)");
  EXPECT_EQ(f.problem,
            "expected WIDTH x HEIGHT = 65536 x 65536 = 4294967296, found 0");
  h.points = "POINTS 4294967296";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 10 (POINTS)");
  EXPECT_EQ(f.problem, "expected at most 2147483647 points, found 4294967296");
}

TEST_F(PcdReaderTest, WidthTimesHeightOverflowing64Bits) {
  Header h;
  h.width = "WIDTH 4294967296";
  h.height = "HEIGHT 4294967296";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 8 (HEIGHT)");
  EXPECT_EQ(f.problem,
            "expected WIDTH x HEIGHT within 64 bits, found 4294967296 x "
            "4294967296");
}

TEST_F(PcdReaderTest, MaxPointsOption) {
  CloudReadOptions options;
  options.max_points = 1;
  const Failure f = ErrorOf(Header().Text() + "0 0 0\n1 1 1\n", options);
  EXPECT_EQ(f.where, "line 10 (POINTS)");
  EXPECT_EQ(f.problem, "expected at most 1 points, found 2");
}

TEST_F(PcdReaderTest, SizeTypeCountLengthsMustMatchFields) {
  Header h;
  h.size = "SIZE 4 4";
  Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 4 (SIZE)");
  EXPECT_EQ(f.problem, "expected 3 values (one per field in FIELDS), found 2");
  h = Header();
  h.type = "TYPE F F F F";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 5 (TYPE)");
  EXPECT_EQ(f.problem, "expected 3 values (one per field in FIELDS), found 4");
  h = Header();
  h.count = "COUNT 1";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 6 (COUNT)");
  EXPECT_EQ(f.problem, "expected 3 values (one per field in FIELDS), found 1");
}

TEST_F(PcdReaderTest, BadTypeSizeAndCountValues) {
  Header h;
  h.type = "TYPE F X F";
  Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 5 (TYPE, field 'y')");
  EXPECT_EQ(f.problem, "expected F, I or U, found 'X'");
  h = Header();
  h.size = "SIZE 4 2 4";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 4 (SIZE, field 'y')");
  EXPECT_EQ(f.problem, "expected 4 or 8 for TYPE F, found '2'");
  h = Header();
  h.size = "SIZE 4 4 3";
  h.type = "TYPE F F U";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 4 (SIZE, field 'z')");
  EXPECT_EQ(f.problem, "expected 1, 2, 4 or 8 for TYPE U, found '3'");
  h = Header();
  h.size = "SIZE four 4 4";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 4 (SIZE, field 'x')");
  EXPECT_EQ(f.problem, "expected a positive integer, found 'four'");
  h = Header();
  h.count = "COUNT 1 -1 1";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 6 (COUNT, field 'y')");
  EXPECT_EQ(f.problem, "expected a positive integer, found '-1'");
  h = Header();
  h.count = "COUNT 1 1 0";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.problem, "expected a positive integer, found '0'");
  h = Header();
  h.fields = "FIELDS x y z big";
  h.size = "SIZE 4 4 4 8";
  h.type = "TYPE F F F F";
  h.count = "COUNT 1 1 1 16777216";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 6 (COUNT, field 'big')");
  EXPECT_EQ(f.problem,
            "expected a point size of at most 16777216 bytes, found more");
}

TEST_F(PcdReaderTest, ManyFieldsInLinearTime) {
  // 65536 distinct names parse quickly; one more is refused.
  Header h;
  h.fields = "FIELDS x y z";
  h.size = "SIZE 4 4 4";
  h.type = "TYPE F F F";
  h.count = "COUNT 1 1 1";
  for (int f = 3; f < 65536; ++f) {
    h.fields += " f" + std::to_string(f);
    h.size += " 1";
    h.type += " U";
    h.count += " 1";
  }
  h.width = "WIDTH 0";
  h.points = "POINTS 0";
  EXPECT_EQ(Read(h.Text()).size(), 0);
  h.fields += " extra";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 3 (FIELDS)");
  EXPECT_EQ(f.problem, "expected at most 65536 fields, found 65537");
}

TEST_F(PcdReaderTest, MissingCoordinateField) {
  Header h;
  h.fields = "FIELDS x y intensity";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 3 (FIELDS)");
  EXPECT_EQ(f.problem,
            "expected a field named z, found none (fields: 'x' 'y' "
            "'intensity')");
}

TEST_F(PcdReaderTest, CoordinateWithCountAboveOne) {
  Header h;
  h.count = "COUNT 2 1 1";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 6 (COUNT, field 'x')");
  EXPECT_EQ(f.problem, "expected COUNT 1, found 2");
}

TEST_F(PcdReaderTest, DuplicateFieldName) {
  Header h;
  h.fields = "FIELDS x y x";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 3 (FIELDS, field 'x')");
  EXPECT_EQ(f.problem, "expected distinct field names, found 'x' twice");
}

TEST_F(PcdReaderTest, MissingAndRepeatedHeaderLines) {
  Header h;
  h.width = "";
  Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 10 (DATA)");
  EXPECT_EQ(f.problem, "expected a WIDTH line before DATA, found none");
  h = Header();
  h.height = "WIDTH 2";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 8 (WIDTH)");
  EXPECT_EQ(f.problem,
            "expected one WIDTH line, found a second one (the first is on "
            "line 7)");
  h = Header();
  h.fields = "";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.problem, "expected a FIELDS line before DATA, found none");
}

TEST_F(PcdReaderTest, UnknownHeaderKeyword) {
  Header h;
  h.count = "COLUMNS x y z";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 6");
  EXPECT_EQ(f.problem,
            "expected a PCD header keyword (VERSION, FIELDS, SIZE, TYPE, "
            "COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS or DATA), found "
            "'COLUMNS'");
}

TEST_F(PcdReaderTest, UnsupportedVersion) {
  Header h;
  h.version = "VERSION 0.5";
  const Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 2 (VERSION)");
  EXPECT_EQ(f.problem, "expected 0.6 or 0.7, found '0.5'");
}

TEST_F(PcdReaderTest, BadViewpoint) {
  Header h;
  h.viewpoint = "VIEWPOINT 0 0 0 1 0 0";
  Failure f = ErrorOf(h.Text());
  EXPECT_EQ(f.where, "line 9 (VIEWPOINT)");
  EXPECT_EQ(f.problem, "expected 7 values (tx ty tz qw qx qy qz), found 6");
  h.viewpoint = "VIEWPOINT 0 0 nan 1 0 0 0";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.problem,
            "expected 7 finite numbers (tx ty tz qw qx qy qz), found 'nan'");
  h.viewpoint = "VIEWPOINT 0 0 0 0 0 0 0";
  f = ErrorOf(h.Text());
  EXPECT_EQ(f.problem,
            "expected a unit quaternion qw qx qy qz, found norm "
            "0.000000");
}

// --- ascii data -------------------------------------------------------------

TEST_F(PcdReaderTest, AsciiWrongValueCount) {
  const Failure f = ErrorOf(Header().Text() + "1 2 3\n4.0 5.0\n");
  EXPECT_EQ(f.where, "line 13");
  EXPECT_EQ(f.problem, "expected 3 values ('x' 'y' 'z'), found 2");
}

TEST_F(PcdReaderTest, AsciiNotANumber) {
  Failure f = ErrorOf(Header().Text() + "1 2 3\n4 five 6\n");
  EXPECT_EQ(f.where, "line 13 (field 'y')");
  EXPECT_EQ(f.problem, "expected a number of TYPE F SIZE 4, found 'five'");
  Header h;
  h.type = "TYPE F F U";
  h.size = "SIZE 4 4 1";
  f = ErrorOf(h.Text() + "1 2 3\n4 5 256\n");
  EXPECT_EQ(f.where, "line 13 (field 'z')");
  EXPECT_EQ(f.problem, "expected a number of TYPE U SIZE 1, found '256'");
  f = ErrorOf(h.Text() + "1 2 3\n4 5 1.5\n");
  EXPECT_EQ(f.problem, "expected a number of TYPE U SIZE 1, found '1.5'");
}

TEST_F(PcdReaderTest, AsciiCountAboveOneElementNamed) {
  Header h;
  h.fields = "FIELDS x y z fpfh";
  h.size = "SIZE 4 4 4 4";
  h.type = "TYPE F F F F";
  h.count = "COUNT 1 1 1 3";
  const Failure f = ErrorOf(h.Text() + "1 2 3 0 0 0\n4 5 6 0 x 0\n");
  EXPECT_EQ(f.where, "line 13 (field 'fpfh'[1])");
}

TEST_F(PcdReaderTest, AsciiTooFewRows) {
  Header h;
  h.width = "WIDTH 3";
  h.points = "POINTS 3";
  const Failure f = ErrorOf(h.Text() + "1.00 2.00 3.00\n4.00 5.00 6.00\n");
  EXPECT_EQ(f.where, "line 14");
  EXPECT_EQ(f.problem, "expected 3 points, found 2 (end of file)");
}

TEST_F(PcdReaderTest, AsciiTooManyRows) {
  const Failure f = ErrorOf(Header().Text() + "1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_EQ(f.where, "line 14");
  EXPECT_EQ(f.problem,
            "expected the end of the data after 2 points (POINTS), found "
            "'7 8 9'");
}

TEST_F(PcdReaderTest, AsciiDeclaringMorePointsThanBytes) {
  Header h;
  h.width = "WIDTH 1000000";
  h.points = "POINTS 1000000";
  const Failure f = ErrorOf(h.Text() + "1 2 3\n");
  EXPECT_THAT(f.where, StartsWith("byte "));
  EXPECT_THAT(f.where, HasSubstr("(DATA ascii)"));
  EXPECT_EQ(f.problem,
            "expected at least 1000000 lines of 3 values, found 6 bytes of "
            "data");
}

// --- binary data -------------------------------------------------------------

TEST_F(PcdReaderTest, BinaryShorterThanDeclared) {
  const std::string header = Binary(3).Text();
  const std::string bytes =
      header + FloatRows({{1, 2, 3}, {4, 5, 6}}) + std::string(4, '\0');
  const Failure f = ErrorOf(bytes);
  EXPECT_EQ(f.where,
            "byte " + std::to_string(header.size()) + " (DATA binary)");
  EXPECT_EQ(f.problem,
            "expected 36 bytes (3 points x 12 bytes), found 28 (file "
            "truncated)");
}

// POINTS smaller than the data: the rest is points, not padding.
TEST_F(PcdReaderTest, BinaryLongerThanDeclared) {
  const std::string header = Binary(2).Text();
  const std::string bytes =
      header + FloatRows({{1, 2, 3}, {4, 5, 6}, {7.1f, 8, 9}}) + "\n";
  const Failure f = ErrorOf(bytes);
  EXPECT_EQ(f.where,
            "byte " + std::to_string(header.size() + 24) + " (DATA binary)");
  EXPECT_EQ(f.problem,
            "expected the end of the data after 2 points (POINTS) or "
            "padding, found 13 more bytes of data (POINTS smaller than the "
            "data)");
  // NUL and whitespace padding is still fine.
  EXPECT_EQ(Read(header + FloatRows({{1, 2, 3}, {4, 5, 6}}) +
                 std::string(7, '\0') + " \n")
                .size(),
            2);
}

TEST_F(PcdReaderTest, BinaryHugePointCountInTinyFile) {
  // POINTS 4e9-ish within the cap would need gigabytes: refused before any
  // allocation.
  Header h = Binary(2000000000);
  const Failure f = ErrorOf(h.Text() + FloatRows({{1, 2, 3}}));
  EXPECT_EQ(f.problem,
            "expected 24000000000 bytes (2000000000 points x 12 bytes), "
            "found 12 (file truncated)");
}

TEST_F(PcdReaderTest, CompressedSizesMissing) {
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  const std::string header = h.Text();
  const Failure f = ErrorOf(header + "abc");
  EXPECT_EQ(f.where, "byte " + std::to_string(header.size()) +
                         " (DATA binary_compressed)");
  EXPECT_EQ(f.problem,
            "expected 8 bytes of sizes (compressed, uncompressed), found 3 "
            "bytes");
}

TEST_F(PcdReaderTest, CompressedUncompressedSizeDisagrees) {
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  const std::string header = h.Text();
  const std::string raw(20, '\0');
  const Failure f = ErrorOf(header + CompressedBody(LiteralLzf(raw), 20));
  EXPECT_EQ(f.where, "byte " + std::to_string(header.size() + 4) +
                         " (uncompressed size)");
  EXPECT_EQ(f.problem, "expected 24 bytes (2 points x 12 bytes), found 20");
}

TEST_F(PcdReaderTest, CompressedSizeBeyondFile) {
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  const std::string header = h.Text();
  std::string body;
  Put(std::uint32_t{1000}, &body);
  Put(std::uint32_t{24}, &body);
  body += LiteralLzf(std::string(24, '\0'));
  const Failure f = ErrorOf(header + body);
  EXPECT_EQ(f.where,
            "byte " + std::to_string(header.size()) + " (compressed size)");
  EXPECT_EQ(f.problem,
            "expected at most the 25 bytes left in the file, found 1000 (file "
            "truncated)");
}

TEST_F(PcdReaderTest, CompressedUncompressedSizeUnreachable) {
  // 10^8 points declared (1.2 GB decompressed) with 4 bytes of LZF data:
  // refused before allocating the buffer.
  Header h = Binary(100000000);
  h.data = "DATA binary_compressed";
  const Failure f = ErrorOf(h.Text() + CompressedBody(std::string("\x02"
                                                                  "abc",
                                                                  4),
                                                      1200000000u));
  EXPECT_EQ(f.problem,
            "expected at most 352 bytes (88 x 4 bytes of LZF data), found "
            "1200000000");
}

TEST_F(PcdReaderTest, CompressedLzfBlockShorterThanDeclared) {
  // The heap overflow of PCL 1.13: LZF data decoding to fewer bytes than
  // points x point size.
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  const std::string header = h.Text();
  const std::string lzf = LiteralLzf(std::string(12, '\x01'));
  const Failure f = ErrorOf(header + CompressedBody(lzf, 24));
  EXPECT_EQ(f.where, "byte " + std::to_string(header.size() + 8 + lzf.size()) +
                         " (LZF data)");
  EXPECT_EQ(f.problem,
            "expected LZF data decompressing to 24 bytes, found 12 (data "
            "shorter than declared)");
}

TEST_F(PcdReaderTest, CompressedLzfBlockLongerThanDeclared) {
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  const std::string header = h.Text();
  const std::string lzf = LiteralLzf(std::string(30, '\x01'));
  const Failure f = ErrorOf(header + CompressedBody(lzf, 24));
  EXPECT_EQ(f.where,
            "byte " + std::to_string(header.size() + 8) + " (LZF data)");
  EXPECT_EQ(f.problem,
            "expected LZF data decompressing to 24 bytes, found an instruction "
            "writing 30 bytes after 0 (data longer than declared)");
}

TEST_F(PcdReaderTest, CompressedBackReferenceBeforeStart) {
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  const std::string header = h.Text();
  // 4 literal bytes, then a reference to distance 100.
  std::string lzf = LiteralLzf("abcd");
  lzf += static_cast<char>(1 << 5);
  lzf += static_cast<char>(99);
  const Failure f = ErrorOf(header + CompressedBody(lzf, 24));
  EXPECT_EQ(f.where,
            "byte " + std::to_string(header.size() + 8 + 5) + " (LZF data)");
  EXPECT_EQ(f.problem,
            "expected a back-reference within the 4 bytes decompressed so "
            "far, found distance 100");
}

TEST_F(PcdReaderTest, CompressedTruncatedInstruction) {
  Header h = Binary(2);
  h.data = "DATA binary_compressed";
  std::string lzf = LiteralLzf("abcd");
  lzf += static_cast<char>(7 << 5);  // Long reference cut after its control.
  const Failure f = ErrorOf(h.Text() + CompressedBody(lzf, 24));
  EXPECT_EQ(f.problem,
            "expected a complete LZF instruction, found the end of the LZF "
            "data after 4 of 24 decompressed bytes");
}

// --- Valid files -----------------------------------------------------------

TEST_F(PcdReaderTest, AsciiDropsAndCountsNonFinitePoints) {
  Header h;
  h.width = "WIDTH 4";
  h.points = "POINTS 4";
  const PointCloud cloud =
      Read(h.Text() + "1 2 3\nnan nan nan\n4 inf 6\n-1.5e-1 2E2 0\n");
  EXPECT_EQ(cloud.stats.points_declared, 4);
  EXPECT_EQ(cloud.stats.points_valid, 2);
  EXPECT_EQ(cloud.stats.points_dropped_nonfinite, 2);
  ASSERT_EQ(cloud.points.cols(), 2);
  EXPECT_EQ(cloud.points.col(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(cloud.points(0, 1), static_cast<double>(-0.15f));
  EXPECT_EQ(cloud.points(1, 1), 200.0);
  EXPECT_FALSE(cloud.organized);
  EXPECT_EQ(cloud.pixels.cols(), 0);
  EXPECT_FALSE(cloud.has_rgb());
  EXPECT_EQ(cloud.width, 4);
  EXPECT_EQ(cloud.height, 1);
}

TEST_F(PcdReaderTest, AsciiFloatFieldsAreRoundedToFloat) {
  // As in binary, an F 4 coordinate is a float; F 8 keeps every digit.
  Header h;
  h.size = "SIZE 4 8 4";
  const PointCloud cloud = Read(h.Text() + "0.1 0.1 1e39\n0.2 0.3 0.4\n");
  ASSERT_EQ(cloud.size(), 1);  // 1e39 overflows a float: dropped as Inf.
  EXPECT_EQ(cloud.points(0, 0), static_cast<double>(0.2f));
  EXPECT_EQ(cloud.points(1, 0), 0.3);
  EXPECT_EQ(cloud.points(2, 0), static_cast<double>(0.4f));
  EXPECT_EQ(cloud.stats.points_dropped_nonfinite, 1);
}

TEST_F(PcdReaderTest, OrganizedCloudKeepsGridAndPixelMap) {
  Header h;
  h.width = "WIDTH 3";
  h.height = "HEIGHT 2";
  h.points = "POINTS 6";
  const PointCloud cloud = Read(h.Text() +
                                "0 0 1\nnan 0 0\n2 0 1\n"
                                "0 1 1\n1 1 1\nnan nan nan\n");
  EXPECT_TRUE(cloud.organized);
  EXPECT_EQ(cloud.width, 3);
  EXPECT_EQ(cloud.height, 2);
  ASSERT_EQ(cloud.size(), 4);
  ASSERT_EQ(cloud.pixels.cols(), 4);
  EXPECT_EQ(cloud.pixels.col(0), Eigen::Vector2i(0, 0));
  EXPECT_EQ(cloud.pixels.col(1), Eigen::Vector2i(0, 2));
  EXPECT_EQ(cloud.pixels.col(2), Eigen::Vector2i(1, 0));
  EXPECT_EQ(cloud.pixels.col(3), Eigen::Vector2i(1, 1));
  EXPECT_EQ(cloud.points.col(3), Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(cloud.stats.points_dropped_nonfinite, 2);
}

TEST_F(PcdReaderTest, HeaderVariants) {
  // v0.6 (no VIEWPOINT), no COUNT, comments, blank lines, CRLF, tabs.
  const std::string text =
      "# comment\r\nVERSION .6\r\n\r\nFIELDS\tx y z\r\nSIZE 4 4 4\r\n"
      "TYPE F F F\r\n# inner comment\r\nWIDTH 1\r\nHEIGHT 1\r\n"
      "POINTS 1\r\nDATA ascii\r\n\r\n  0.5 -0.25 1e1  \r\n\r\n";
  const PointCloud cloud = Read(text);
  ASSERT_EQ(cloud.size(), 1);
  EXPECT_EQ(cloud.points.col(0), Eigen::Vector3d(0.5, -0.25, 10));
  EXPECT_TRUE(cloud.viewpoint_orientation.coeffs().isApprox(
      Eigen::Quaterniond::Identity().coeffs()));
}

TEST_F(PcdReaderTest, ViewpointIsRead) {
  Header h;
  h.viewpoint = "VIEWPOINT 1 2 3 0 1 0 0";
  const PointCloud cloud = Read(h.Text() + "0 0 0\n1 1 1\n");
  EXPECT_EQ(cloud.viewpoint_origin, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(cloud.viewpoint_orientation.w(), 0.0);
  EXPECT_EQ(cloud.viewpoint_orientation.x(), 1.0);
}

TEST_F(PcdReaderTest, EmptyCloudInEveryEncoding) {
  Header h;
  h.width = "WIDTH 0";
  h.points = "POINTS 0";
  for (const char* data : {"DATA ascii", "DATA binary"}) {
    h.data = data;
    const PointCloud cloud = Read(h.Text());
    EXPECT_EQ(cloud.size(), 0);
    EXPECT_EQ(cloud.stats.points_declared, 0);
  }
  h.data = "DATA binary_compressed";
  EXPECT_EQ(Read(h.Text() + CompressedBody("", 0)).size(), 0);
}

// Fields of every type around x y z, an fpfh-like COUNT 33 field and a
// padding field, in all three encodings.
struct MixedCloud {
  Header header;
  std::vector<std::string> ascii_rows;
  std::string row_major;
  std::string field_major;
};

MixedCloud MakeMixed() {
  MixedCloud m;
  m.header.fields = "FIELDS i8 x fpfh y u16 z _ rgba u64";
  m.header.size = "SIZE 1 8 4 2 2 4 1 4 8";
  m.header.type = "TYPE I F F I U U U U U";
  m.header.count = "COUNT 1 1 33 1 1 1 3 1 1";
  m.header.width = "WIDTH 3";
  m.header.points = "POINTS 3";
  const double xs[3] = {0.125, -2.5, std::nan("")};
  const std::int16_t ys[3] = {-300, 7, 1};
  const std::uint32_t zs[3] = {4000000000u, 0, 1};
  const std::uint32_t colours[3] = {0xff102030u, 0x00a0b0c0u, 0};
  std::vector<std::string> fields(9);  // Field-major blocks.
  for (int i = 0; i < 3; ++i) {
    std::string row, text;
    auto add = [&](int field, auto value, const std::string& token) {
      std::string bytes;
      Put(value, &bytes);
      row += bytes;
      fields[field] += bytes;
      text += (text.empty() ? "" : " ") + token;
    };
    add(0, static_cast<std::int8_t>(-5 * i), std::to_string(-5 * i));
    add(1, xs[i], i == 2 ? std::string("nan") : std::to_string(xs[i]));
    for (int k = 0; k < 33; ++k) add(2, 0.5f * k, std::to_string(0.5 * k));
    add(3, ys[i], std::to_string(ys[i]));
    add(4, static_cast<std::uint16_t>(65535 - i), std::to_string(65535 - i));
    add(5, zs[i], std::to_string(zs[i]));
    for (int k = 0; k < 3; ++k) add(6, std::uint8_t{9}, "9");
    add(7, colours[i], std::to_string(colours[i]));
    add(8, std::uint64_t{18446744073709551615u}, "18446744073709551615");
    m.row_major += row;
    m.ascii_rows.push_back(text);
  }
  for (const std::string& block : fields) m.field_major += block;
  return m;
}

void ExpectMixed(const PointCloud& cloud) {
  ASSERT_EQ(cloud.size(), 2);
  EXPECT_EQ(cloud.stats.points_dropped_nonfinite, 1);
  EXPECT_EQ(cloud.points.col(0), Eigen::Vector3d(0.125, -300, 4000000000.0));
  EXPECT_EQ(cloud.points.col(1), Eigen::Vector3d(-2.5, 7, 0));
  ASSERT_TRUE(cloud.has_rgb());
  EXPECT_EQ(cloud.rgb.col(0).cast<int>(), Eigen::Vector3i(0x10, 0x20, 0x30));
  EXPECT_EQ(cloud.rgb.col(1).cast<int>(), Eigen::Vector3i(0xa0, 0xb0, 0xc0));
}

TEST_F(PcdReaderTest, MixedFieldTypesAscii) {
  const MixedCloud m = MakeMixed();
  std::string text = m.header.Text();
  for (const std::string& row : m.ascii_rows) text += row + "\n";
  ExpectMixed(Read(text));
}

TEST_F(PcdReaderTest, MixedFieldTypesBinary) {
  MixedCloud m = MakeMixed();
  m.header.data = "DATA binary";
  // Trailing padding (as PCL writes) is ignored.
  ExpectMixed(Read(m.header.Text() + m.row_major + std::string(100, '\0')));
}

TEST_F(PcdReaderTest, MixedFieldTypesBinaryCompressed) {
  MixedCloud m = MakeMixed();
  m.header.data = "DATA binary_compressed";
  const auto size = static_cast<std::uint32_t>(m.field_major.size());
  ExpectMixed(
      Read(m.header.Text() + CompressedBody(LiteralLzf(m.field_major), size)));
  const std::vector<std::uint8_t> packed = LzfCompress(
      reinterpret_cast<const std::uint8_t*>(m.field_major.data()), size);
  ExpectMixed(
      Read(m.header.Text() +
           CompressedBody(std::string(packed.begin(), packed.end()), size) +
           std::string(17, '\0')));
}

TEST_F(PcdReaderTest, AsciiPackedColourAsFloatBits) {
  // Older PCL writes rgb (TYPE F) as the float that has the colour's bits.
  const std::uint32_t colour = 0x00ff8001u;
  float as_float;
  std::memcpy(&as_float, &colour, sizeof as_float);
  char token[64];
  std::snprintf(token, sizeof token, "%.9g", as_float);
  Header h;
  h.fields = "FIELDS x y z rgb";
  h.size = "SIZE 4 4 4 4";
  h.type = "TYPE F F F F";
  h.count = "COUNT 1 1 1 1";
  const PointCloud cloud = Read(h.Text() + "1 2 3 " + std::string(token) +
                                "\n4 5 6 " + std::to_string(colour) + "\n");
  ASSERT_TRUE(cloud.has_rgb());
  EXPECT_EQ(cloud.rgb.col(0).cast<int>(), Eigen::Vector3i(0xff, 0x80, 0x01));
  EXPECT_EQ(cloud.rgb.col(1).cast<int>(), Eigen::Vector3i(0xff, 0x80, 0x01));
}

TEST_F(PcdReaderTest, ParseFromMemoryNamesTheBuffer) {
  EXPECT_THAT([] { ParsePcd("", "buffer"); },
              ::testing::ThrowsMessage<CloudError>(
                  "buffer: (file): expected a PCD header, found an empty "
                  "file"));
  const PointCloud cloud = ParsePcd(Header().Text() + "1 2 3\n4 5 6", "mem");
  EXPECT_EQ(cloud.size(), 2);
}

// --- Robustness: every prefix and random corruptions -----------------------

void ExpectOnlyCloudErrors(const std::string& bytes) {
  try {
    const PointCloud cloud = ParsePcd(bytes, "fuzz");
    EXPECT_EQ(cloud.stats.points_valid + cloud.stats.points_dropped_nonfinite,
              cloud.stats.points_declared);
    EXPECT_EQ(cloud.points.cols(), cloud.stats.points_valid);
    EXPECT_TRUE(cloud.points.allFinite());
  } catch (const CloudError&) {
    // Expected for most corruptions.
  }
}

TEST_F(PcdReaderTest, EveryPrefixOfValidFilesFailsCleanly) {
  MixedCloud m = MakeMixed();
  std::vector<std::string> files;
  std::string ascii = m.header.Text();
  for (const std::string& row : m.ascii_rows) ascii += row + "\n";
  files.push_back(ascii);
  m.header.data = "DATA binary";
  files.push_back(m.header.Text() + m.row_major);
  m.header.data = "DATA binary_compressed";
  const std::vector<std::uint8_t> packed =
      LzfCompress(reinterpret_cast<const std::uint8_t*>(m.field_major.data()),
                  m.field_major.size());
  files.push_back(
      m.header.Text() +
      CompressedBody(std::string(packed.begin(), packed.end()),
                     static_cast<std::uint32_t>(m.field_major.size())));
  for (const std::string& file : files) {
    ParsePcd(file, "whole");  // The complete file parses.
    for (std::size_t n = 0; n < file.size(); ++n) {
      ExpectOnlyCloudErrors(file.substr(0, n));
    }
  }
}

TEST_F(PcdReaderTest, RandomCorruptionsFailCleanly) {
  MixedCloud m = MakeMixed();
  m.header.data = "DATA binary_compressed";
  const std::vector<std::uint8_t> packed =
      LzfCompress(reinterpret_cast<const std::uint8_t*>(m.field_major.data()),
                  m.field_major.size());
  const std::string file =
      m.header.Text() +
      CompressedBody(std::string(packed.begin(), packed.end()),
                     static_cast<std::uint32_t>(m.field_major.size()));
  std::mt19937 rng(2012);
  std::uniform_int_distribution<std::size_t> position(0, file.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string corrupt = file;
    const int edits = 1 + trial % 4;
    for (int e = 0; e < edits; ++e) {
      corrupt[position(rng)] = static_cast<char>(byte(rng));
    }
    ExpectOnlyCloudErrors(corrupt);
  }
}

// --- Real data (skipped when ../shared/data is absent) --------------------

std::filesystem::path PcdData(const std::string& name) {
  return testing_data::SharedData() / "pcd" / name;
}

struct Box {
  Eigen::Vector3d min, max;
};

Box BoundingBox(const PointCloud& cloud) {
  return {cloud.points.rowwise().minCoeff(), cloud.points.rowwise().maxCoeff()};
}

TEST(PcdRealDataTest, TableSceneOrganizedWithNaNs) {
  const auto path = PcdData("table_scene_mug_stereo_textured.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  const Timer timer;
  const PointCloud cloud = ReadPcd(path.string());
  const double ms = timer.ElapsedMs();
  std::cout << "table scene load: " << ms << " ms, " << cloud.size()
            << " valid of " << cloud.stats.points_declared << std::endl;
  ::testing::Test::RecordProperty("table_scene_load_ms", std::to_string(ms));
  EXPECT_TRUE(cloud.organized);
  EXPECT_EQ(cloud.width, 640);
  EXPECT_EQ(cloud.height, 480);
  EXPECT_EQ(cloud.stats.points_declared, 307200);
  EXPECT_GT(cloud.stats.points_dropped_nonfinite, 1000);
  EXPECT_GT(cloud.stats.points_valid, 100000);
  EXPECT_EQ(cloud.stats.points_valid + cloud.stats.points_dropped_nonfinite,
            307200);
  EXPECT_EQ(cloud.pixels.cols(), cloud.size());
  EXPECT_TRUE(cloud.has_rgb());
  EXPECT_TRUE(cloud.points.allFinite());
  // A table about a metre or two in front of a stereo camera.
  const Box box = BoundingBox(cloud);
  EXPECT_GT(box.min.z(), 0.0);
  EXPECT_LT(box.max.z(), 5.0);
  EXPECT_LT((box.max - box.min).head<2>().maxCoeff(), 5.0);
  EXPECT_GT((box.max - box.min).minCoeff(), 0.1);
  EXPECT_EQ(cloud.viewpoint_orientation.x(), 1.0);
}

TEST(PcdRealDataTest, MilkCartonBinaryCompressed) {
  const auto path = PcdData("milk.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  const PointCloud cloud = ReadPcd(path.string());
  EXPECT_FALSE(cloud.organized);
  EXPECT_EQ(cloud.stats.points_declared, 13704);
  EXPECT_EQ(cloud.stats.points_valid, 13704);
  const Box box = BoundingBox(cloud);
  const Eigen::Vector3d extent = box.max - box.min;
  // A carton: every side between 2 cm and 40 cm.
  EXPECT_GT(extent.minCoeff(), 0.02);
  EXPECT_LT(extent.maxCoeff(), 0.4);
}

TEST(PcdRealDataTest, KinectSequenceFrames) {
  const auto folder = PcdData("kinect_sequence");
  DSAVOID_REQUIRE_SHARED(folder);
  int frames = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".pcd") continue;
    const PointCloud cloud = ReadPcd(entry.path().string());
    ++frames;
    EXPECT_TRUE(cloud.organized) << entry.path();
    EXPECT_EQ(cloud.width * cloud.height, 307200);
    EXPECT_GT(cloud.stats.points_valid, 100000) << entry.path();
    EXPECT_GT(cloud.stats.points_dropped_nonfinite, 0) << entry.path();
    const Box box = BoundingBox(cloud);
    EXPECT_GT(box.min.z(), 0.3);  // Kinect range starts near 0.5 m.
    EXPECT_LT(box.max.z(), 10.0);
  }
  EXPECT_EQ(frames, 3);
}

TEST(PcdRealDataTest, BunnyAscii) {
  const auto path = PcdData("bun0.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  const PointCloud cloud = ReadPcd(path.string());
  EXPECT_EQ(cloud.stats.points_declared, 397);
  EXPECT_EQ(cloud.stats.points_valid, 397);
  const Eigen::Vector3d extent =
      BoundingBox(cloud).max - BoundingBox(cloud).min;
  EXPECT_GT(extent.minCoeff(), 0.01);  // The Stanford bunny, ~15 cm.
  EXPECT_LT(extent.maxCoeff(), 0.5);
}

TEST(PcdRealDataTest, CarBinaryCompressed) {
  const auto path = PcdData("car6.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  const PointCloud cloud = ReadPcd(path.string());
  EXPECT_EQ(cloud.stats.points_declared, 10031);
  EXPECT_EQ(cloud.stats.points_valid + cloud.stats.points_dropped_nonfinite,
            10031);
  EXPECT_GT(cloud.stats.points_valid, 10000);
  const Eigen::Vector3d extent =
      BoundingBox(cloud).max - BoundingBox(cloud).min;
  EXPECT_GT(extent.maxCoeff(), 0.1);
  EXPECT_LT(extent.maxCoeff(), 50.0);
}

}  // namespace
}  // namespace dsavoid
