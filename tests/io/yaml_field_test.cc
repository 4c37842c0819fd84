#include "dsavoid/io/yaml_field.h"

#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "dsavoid/io/yaml_error.h"

namespace dsavoid {
namespace {

YamlField Root(const std::string& yaml) {
  return YamlField(ParseYamlDocument(yaml, "f.yaml"), "f.yaml", "");
}

// The message of the YamlError `call` throws ("" if none).
template <typename Call>
std::string ErrorOf(const Call& call) {
  try {
    call();
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

TEST(ParseFiniteNumberTest, AcceptsPlainDecimalNumbersOnly) {
  double v = 0;
  EXPECT_TRUE(ParseFiniteNumber("1", &v));
  EXPECT_EQ(v, 1.0);
  EXPECT_TRUE(ParseFiniteNumber("+2.5", &v));
  EXPECT_EQ(v, 2.5);
  EXPECT_TRUE(ParseFiniteNumber("-.5e-3", &v));
  EXPECT_EQ(v, -0.5e-3);
  EXPECT_TRUE(ParseFiniteNumber("3.", &v));
  EXPECT_EQ(v, 3.0);
  for (const char* bad : {"", "+", "-", "nan", "inf", "-inf", ".nan", "1e999",
                          "0x10", "1,5", " 1", "1 ", "1e", "one", "++1"}) {
    EXPECT_FALSE(ParseFiniteNumber(bad, &v)) << bad;
  }
}

TEST(FormatNumberTest, ShortestExactForm) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-3.0), "-3");
  EXPECT_EQ(FormatNumber(1e-300), "1e-300");
  const double third = 1.0 / 3.0;
  double back = 0;
  ASSERT_TRUE(ParseFiniteNumber(FormatNumber(third), &back));
  EXPECT_EQ(back, third);
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
}

TEST(YamlFieldTest, PathsOfChildrenAndElements) {
  const YamlField root = Root("a: {b: [1, 2, {c: x}]}");
  EXPECT_EQ(root.path(), "(document)");
  const YamlField c = root.Child("a").Child("b").Element(2).Child("c");
  EXPECT_EQ(c.path(), "a.b[2].c");
  EXPECT_EQ(c.String(), "x");
  EXPECT_EQ(root.Child("a").Child("b").Element(0).Number(), 1.0);
  EXPECT_FALSE(root.Child("z").IsDefined());
  EXPECT_EQ(ErrorOf([&] { root.Required("z"); }),
            "f.yaml: z: required key is missing");
  EXPECT_EQ(ErrorOf([&] { root.Child("a").Child("b").Child("q"); }),
            "f.yaml: a.b: must be a mapping, got a list");
}

TEST(YamlFieldTest, NumbersAndRanges) {
  const YamlField root =
      Root("a: 1.5\nb: -2\nc: '3'\nd: .inf\ne: x\nf: [1]\ng:\nh: 7\ni: 7.0");
  EXPECT_EQ(root.Child("a").Number(), 1.5);
  EXPECT_EQ(root.Child("a").NumberAbove(1.0), 1.5);
  EXPECT_EQ(root.Child("a").NumberAtLeast(1.5), 1.5);
  EXPECT_EQ(ErrorOf([&] { root.Child("a").NumberAbove(1.5); }),
            "f.yaml: a: must be > 1.5, got 1.5");
  EXPECT_EQ(ErrorOf([&] { root.Child("b").NumberAtLeast(0); }),
            "f.yaml: b: must be >= 0, got -2");
  EXPECT_EQ(ErrorOf([&] { root.Child("c").Number(); }),
            "f.yaml: c: must be a number, got '3'");
  EXPECT_EQ(ErrorOf([&] { root.Child("d").Number(); }),
            "f.yaml: d: must be a finite number, got '.inf'");
  EXPECT_EQ(ErrorOf([&] { root.Child("e").Number(); }),
            "f.yaml: e: must be a number, got 'x'");
  EXPECT_EQ(ErrorOf([&] { root.Child("f").Number(); }),
            "f.yaml: f: must be a number, got a list");
  EXPECT_EQ(ErrorOf([&] { root.Child("g").Number(); }),
            "f.yaml: g: must be a number, got nothing");
  EXPECT_EQ(root.Child("h").Integer(), 7);
  EXPECT_EQ(ErrorOf([&] { root.Child("i").Integer(); }),
            "f.yaml: i: must be an integer, got '7.0'");
  EXPECT_EQ(ErrorOf([&] { root.Child("c").Integer(); }),
            "f.yaml: c: must be an integer, got '3'");
}

TEST(YamlFieldTest, IntegerIn) {
  const YamlField root = Root("a: 2\nb: 17\nc: 1.5\n");
  EXPECT_EQ(root.Child("a").IntegerIn(2, 16), 2);
  EXPECT_EQ(ErrorOf([&] { root.Child("b").IntegerIn(2, 16); }),
            "f.yaml: b: must be between 2 and 16, got 17");
  EXPECT_EQ(ErrorOf([&] { root.Child("a").IntegerIn(3, 16); }),
            "f.yaml: a: must be between 3 and 16, got 2");
  EXPECT_EQ(ErrorOf([&] { root.Child("c").IntegerIn(0, 9); }),
            "f.yaml: c: must be an integer, got '1.5'");
}

TEST(YamlFieldTest, Booleans) {
  const YamlField root = Root("a: true\nb: False\nc: yes\nd: 'true'\ne: [1]");
  EXPECT_TRUE(root.Child("a").Boolean());
  EXPECT_FALSE(root.Child("b").Boolean());
  EXPECT_EQ(ErrorOf([&] { root.Child("c").Boolean(); }),
            "f.yaml: c: must be true or false, got 'yes'");
  EXPECT_EQ(ErrorOf([&] { root.Child("d").Boolean(); }),
            "f.yaml: d: must be true or false, got a scalar");
  EXPECT_EQ(ErrorOf([&] { root.Child("e").Boolean(); }),
            "f.yaml: e: must be true or false, got a list");
}

TEST(YamlFieldTest, VectorsAndMatrices) {
  const YamlField root = Root(
      "v: [1, 2, 3]\ns: 2\nm: [[1, 2], [3, 4]]\nr: [[1, 2], [3]]\n"
      "x: [1, .nan]\nk: {a: 1}\nq: [1, [2]]");
  EXPECT_EQ(root.Child("v").Vector(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(root.Child("v").Vector(3), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ErrorOf([&] { root.Child("v").Vector(2); }),
            "f.yaml: v: must have 2 numbers, got 3");
  EXPECT_EQ(root.Child("s").ScalarOrVector(3), Eigen::Vector3d(2, 2, 2));
  EXPECT_EQ(root.Child("v").ScalarOrVector(3), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ErrorOf([&] { root.Child("k").ScalarOrVector(2); }),
            "f.yaml: k: must be a number or a list of 2 numbers, got a "
            "mapping");
  EXPECT_EQ(ErrorOf([&] { root.Child("s").Vector(2); }),
            "f.yaml: s: must be a list of 2 numbers, got a scalar");
  Eigen::Matrix2d m;
  m << 1, 2, 3, 4;
  EXPECT_EQ(root.Child("m").Matrix(2, 2), m);
  EXPECT_EQ(root.Child("m").Matrix(-1, -1), m);
  EXPECT_EQ(ErrorOf([&] { root.Child("r").Matrix(2, 2); }),
            "f.yaml: r[1]: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf([&] { root.Child("r").Matrix(-1, -1); }),
            "f.yaml: r[1]: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf([&] { root.Child("v").Matrix(3, 1); }),
            "f.yaml: v[0]: must be a row of 1 numbers, got a scalar");
  EXPECT_EQ(ErrorOf([&] { root.Child("x").Vector(2); }),
            "f.yaml: x[1]: must be a finite number, got '.nan'");
  EXPECT_EQ(ErrorOf([&] { root.Child("q").Vector(2); }),
            "f.yaml: q[1]: must be a number, got a list");
}

TEST(YamlFieldTest, ExpectMap) {
  const YamlField root = Root("a: 1\nb: 2\n");
  root.ExpectMap({"a", "b", "c"});
  EXPECT_EQ(ErrorOf([&] { root.ExpectMap({"a"}); }),
            "f.yaml: b: unknown key (expected one of: a)");
  EXPECT_EQ(ErrorOf([&] { Root("a: 1\na: 2\n").ExpectMap({"a"}); }),
            "f.yaml: a: key given twice");
  EXPECT_EQ(ErrorOf([&] { Root("[1]").ExpectMap({"a"}); }),
            "f.yaml: (document): must be a mapping, got a list");
  EXPECT_EQ(ErrorOf([&] { Root("? [1]\n: 2\n").ExpectMap({"a"}); }),
            "f.yaml: (document): keys must be plain names");
}

TEST(ParseYamlDocumentTest, SyntaxErrorNamesLineAndColumn) {
  const std::string message =
      ErrorOf([] { ParseYamlDocument("a: 1\nb: [1, 2\n", "f.yaml"); });
  EXPECT_EQ(message.rfind("f.yaml: line 3, column 1: YAML syntax error: ", 0),
            0u)
      << message;
}

TEST(YamlFieldTest, ResolveRelativeToTheFilesFolder) {
  EXPECT_EQ(ResolveRelativeTo("configs/s.yaml", "m.off"), "configs/m.off");
  EXPECT_EQ(ResolveRelativeTo("s.yaml", "m.off"), "m.off");
  EXPECT_EQ(ResolveRelativeTo("/a/b/s.yaml", "c/m.off"), "/a/b/c/m.off");
  EXPECT_EQ(ResolveRelativeTo("configs/s.yaml", "/abs/m.off"), "/abs/m.off");
}

TEST(YamlFieldTest, ReadYamlFileThrowsYamlError) {
  try {
    ReadYamlFile("/nonexistent/x.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml: (file): "
                                         "cannot read"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dsavoid
