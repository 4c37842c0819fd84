// The benchmark classification reader (io/classification.h): classes.csv
// and the PSB .cla, their accepted variants and every error message.

#include "dsavoid/io/classification.h"

#include <functional>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

using Labels = std::map<std::string, std::string>;

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string CsvError(const std::string& text) {
  return Message(
      [&] { ParseClassification(text, "c.csv", ClassificationFormat::kCsv); });
}

std::string ClaError(const std::string& text) {
  return Message(
      [&] { ParseClassification(text, "c.cla", ClassificationFormat::kCla); });
}

TEST(ClassificationFormatOfTest, ClaByExtensionElseCsv) {
  EXPECT_EQ(ClassificationFormatOf("db/test.cla"), ClassificationFormat::kCla);
  EXPECT_EQ(ClassificationFormatOf("classes.csv"), ClassificationFormat::kCsv);
  EXPECT_EQ(ClassificationFormatOf("classes"), ClassificationFormat::kCsv);
  // As validate has always read it: the lower-case extension only.
  EXPECT_EQ(ClassificationFormatOf("test.CLA"), ClassificationFormat::kCsv);
}

TEST(ParseClassificationTest, CsvWithExtraColumnsCrlfAndEmptyLines) {
  const Labels labels =
      ParseClassification("model,class,extra\r\nm1,Box,1\n\nm2,Can\nm1,Mug\n",
                          "c.csv", ClassificationFormat::kCsv);
  EXPECT_EQ(labels, (Labels{{"m1", "Mug"}, {"m2", "Can"}}));
  // A header alone: no classes, no error; an empty class is kept.
  EXPECT_TRUE(
      ParseClassification("model,class\n", "c.csv", ClassificationFormat::kCsv)
          .empty());
  EXPECT_EQ(ParseClassification("model,class\nm3,\n", "c.csv",
                                ClassificationFormat::kCsv),
            (Labels{{"m3", ""}}));
}

TEST(ParseClassificationTest, CsvErrorsNameTheLine) {
  EXPECT_EQ(CsvError(""), "c.csv: (file): empty file");
  EXPECT_EQ(CsvError("name,label\n"),
            "c.csv: line 1: expected the header model,class");
  EXPECT_EQ(CsvError("model\n"), "c.csv: line 1: expected model,class");
  EXPECT_EQ(CsvError("model,class\nm1\n"),
            "c.csv: line 2: expected model,class");
  EXPECT_EQ(CsvError("model,class\n\n,Box\n"),
            "c.csv: line 3: empty model name");
}

TEST(ParseClassificationTest, ClaModelIdsBecomeMeshNames) {
  const Labels labels =
      ParseClassification("PSB 1\n2 3\n\nmug 0 2\n4\n7\n\nlamp 0 1\n9\n",
                          "c.cla", ClassificationFormat::kCla);
  EXPECT_EQ(labels, (Labels{{"m4", "mug"}, {"m7", "mug"}, {"m9", "lamp"}}));
  // Any whitespace separates words; a class may have no model.
  EXPECT_EQ(ParseClassification("PSB\t1 2 1 empty 0 0\r\nfull 0 1 12", "c.cla",
                                ClassificationFormat::kCla),
            (Labels{{"m12", "full"}}));
}

TEST(ParseClassificationTest, ClaErrorsNameWhatWasExpected) {
  EXPECT_EQ(ClaError(""), "c.cla: (file): expected the header 'PSB 1'");
  EXPECT_EQ(ClaError("PSB 2\n0 0\n"),
            "c.cla: (file): expected the header 'PSB 1'");
  EXPECT_EQ(ClaError("PSB 1\n"),
            "c.cla: (file): expected the number of classes, found the end");
  EXPECT_EQ(ClaError("PSB 1\n-1 0\n"),
            "c.cla: (file): expected the number of classes, found '-1'");
  EXPECT_EQ(ClaError("PSB 1\n1 1e3\n"),
            "c.cla: (file): expected the number of models, found '1e3'");
  EXPECT_EQ(ClaError("PSB 1\n1 1\nmug\n"), "c.cla: (file): expected class 0");
  EXPECT_EQ(ClaError("PSB 1\n1 1\nmug 0 x\n"),
            "c.cla: (file): expected a model count, found 'x'");
  EXPECT_EQ(ClaError("PSB 1\n1 1\nmug 0 2\n5\n"),
            "c.cla: (file): expected a model id, found the end");
  // More than 9 digits could overflow an int: rejected.
  EXPECT_EQ(ClaError("PSB 1\n1 1\nmug 0 1\n1234567890\n"),
            "c.cla: (file): expected a model id, found '1234567890'");
  EXPECT_EQ(ClaError("PSB 1\n1 1\nmug 0 1\n\xff\n"),
            "c.cla: (file): expected a model id, found '\xff'");
}

TEST(ReadClassificationTest, ReadsTheFileInTheFormatOfItsExtension) {
  const testing::TempDir dir;
  const std::string cla = dir.Write("x.cla", "PSB 1\n1 1\nmug 0 1\n3\n");
  EXPECT_EQ(ReadClassification(cla), (Labels{{"m3", "mug"}}));
  const std::string csv = dir.Write("x.csv", "model,class\nm3,Mug\n");
  EXPECT_EQ(ReadClassification(csv), (Labels{{"m3", "Mug"}}));
  EXPECT_THROW(ReadClassification(dir.File("none.csv")), InputError);
}

}  // namespace
}  // namespace dsavoid
