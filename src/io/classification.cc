#include "dsavoid/io/classification.h"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <vector>

#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"

namespace dsavoid {
namespace {

// Splits text into whitespace-separated words.
std::vector<std::string> Words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

bool IsDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return c >= '0' && c <= '9';
  });
}

// The benchmark's .cla: `PSB 1`, `numClasses numModels`, then per class
// `name parent count` and its `count` model ids.
std::map<std::string, std::string> ParseCla(const std::string& text,
                                            const std::string& path) {
  const std::vector<std::string> w = Words(text);
  std::size_t at = 0;
  const auto fail = [&](const std::string& problem) {
    throw InputError(path, "(file)", problem);
  };
  const auto count = [&](const char* what) {
    if (at >= w.size())
      fail(std::string("expected ") + what + ", found the end");
    const std::string& s = w[at++];
    // At most 9 digits: fits an int.
    if (s.size() > 9 || !IsDigits(s)) {
      fail(std::string("expected ") + what + ", found '" + s + "'");
    }
    return std::stoi(s);
  };
  if (w.size() < 2 || w[0] != "PSB" || w[1] != "1") {
    fail("expected the header 'PSB 1'");
  }
  at = 2;
  const int classes = count("the number of classes");
  count("the number of models");
  std::map<std::string, std::string> labels;
  for (int c = 0; c < classes; ++c) {
    if (at + 1 >= w.size()) fail("expected class " + std::to_string(c));
    const std::string name = w[at++];
    ++at;  // parent
    const int n = count("a model count");
    for (int k = 0; k < n; ++k) {
      labels["m" + std::to_string(count("a model id"))] = name;
    }
  }
  return labels;
}

// A CSV model,class[,...] with a header line.
std::map<std::string, std::string> ParseClassesCsv(const std::string& text,
                                                   const std::string& path) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  std::map<std::string, std::string> labels;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::size_t a = line.find(',');
    if (a == std::string::npos) {
      throw InputError(path, "line " + std::to_string(number),
                       "expected model,class");
    }
    const std::size_t b = line.find(',', a + 1);
    const std::string model = line.substr(0, a);
    const std::string label = line.substr(
        a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
    if (number == 1) {
      if (model != "model" || label != "class") {
        throw InputError(path, "line 1", "expected the header model,class");
      }
      continue;
    }
    if (model.empty()) {
      throw InputError(path, "line " + std::to_string(number),
                       "empty model name");
    }
    labels[model] = label;
  }
  if (number == 0) throw InputError(path, "(file)", "empty file");
  return labels;
}

}  // namespace

ClassificationFormat ClassificationFormatOf(const std::string& path) {
  return std::filesystem::path(path).extension() == ".cla"
             ? ClassificationFormat::kCla
             : ClassificationFormat::kCsv;
}

std::map<std::string, std::string> ParseClassification(
    const std::string& text, const std::string& path,
    ClassificationFormat format) {
  return format == ClassificationFormat::kCla ? ParseCla(text, path)
                                              : ParseClassesCsv(text, path);
}

std::map<std::string, std::string> ReadClassification(const std::string& path) {
  return ParseClassification(ReadTextFile(path), path,
                             ClassificationFormatOf(path));
}

}  // namespace dsavoid
