#include "dsavoid/io/recorded_frames.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

[[noreturn]] void Fail(const std::string& dir, const std::string& problem) {
  throw std::invalid_argument("ListRecordedFrames: " + dir + ": " + problem);
}

bool HasPcdExtension(const std::string& name) {
  if (name.size() <= 4) return false;
  std::string ext = name.substr(name.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  return ext == ".pcd";
}

// Days from 1970-01-01 to the proleptic Gregorian date y-m-d (the usual
// era-based count: 400-year eras of 146097 days, years starting in March).
std::int64_t DaysFromCivil(std::int64_t y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t yoe = y - era * 400;
  const std::int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

bool IsLeap(std::int64_t y) {
  return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

int DaysInMonth(std::int64_t y, int m) {
  static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30,
                                    31, 31, 30, 31, 30, 31};
  return m == 2 && IsLeap(y) ? 29 : kDays[m - 1];
}

// The digits of s[begin, begin + count) as a number, or -1 if one is not a
// digit or the range runs past the end.
std::int64_t Digits(const std::string& s, std::size_t begin,
                    std::size_t count) {
  if (begin + count > s.size()) return -1;
  std::int64_t value = 0;
  for (std::size_t i = begin; i < begin + count; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return -1;
    value = 10 * value + (s[i] - '0');
  }
  return value;
}

// The first timestamp YYYYMMDDThhmmss[.f...] in `name` (a valid calendar
// date and time of day, not inside a longer run of digits) as seconds since
// 1970-01-01 UTC, split into whole seconds and the fraction.
struct Stamp {
  std::int64_t seconds = 0;
  double fraction = 0.0;
};

std::optional<Stamp> FindStamp(const std::string& name) {
  for (std::size_t t = 8; t < name.size(); ++t) {
    if (name[t] != 'T') continue;
    const std::size_t begin = t - 8;
    if (begin > 0 &&
        std::isdigit(static_cast<unsigned char>(name[begin - 1]))) {
      continue;
    }
    const std::int64_t year = Digits(name, begin, 4);
    const std::int64_t month = Digits(name, begin + 4, 2);
    const std::int64_t day = Digits(name, begin + 6, 2);
    const std::int64_t hour = Digits(name, t + 1, 2);
    const std::int64_t minute = Digits(name, t + 3, 2);
    const std::int64_t second = Digits(name, t + 5, 2);
    if (year < 0 || month < 1 || month > 12 || day < 1 || hour < 0 ||
        hour > 23 || minute < 0 || minute > 59 || second < 0 || second > 60) {
      continue;
    }
    if (day > DaysInMonth(year, static_cast<int>(month))) continue;
    std::size_t end = t + 7;
    double fraction = 0.0;
    if (end + 1 < name.size() && name[end] == '.' &&
        std::isdigit(static_cast<unsigned char>(name[end + 1]))) {
      double unit = 0.1;
      for (++end; end < name.size() &&
                  std::isdigit(static_cast<unsigned char>(name[end]));
           ++end) {
        fraction += unit * (name[end] - '0');
        unit *= 0.1;
      }
    } else if (end < name.size() &&
               std::isdigit(static_cast<unsigned char>(name[end]))) {
      continue;  // more digits than hhmmss
    }
    Stamp stamp;
    stamp.seconds =
        DaysFromCivil(year, static_cast<int>(month), static_cast<int>(day)) *
            86400 +
        hour * 3600 + minute * 60 + second;
    stamp.fraction = fraction;
    return stamp;
  }
  return std::nullopt;
}

}  // namespace

std::vector<RecordedFrame> ListRecordedFrames(const std::string& dir,
                                              double rate_hz) {
  namespace fs = std::filesystem;
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) {
    Fail(dir,
         "the frame rate must be finite and > 0, got " + FormatNumber(rate_hz));
  }
  std::error_code error;
  const fs::file_status status = fs::status(dir, error);
  if (!fs::exists(status)) Fail(dir, "no such directory");
  if (!fs::is_directory(status)) Fail(dir, "not a directory");
  std::vector<std::string> names;
  fs::directory_iterator it(dir, error);
  if (error) Fail(dir, "cannot list: " + error.message());
  for (; it != fs::directory_iterator(); it.increment(error)) {
    if (error) Fail(dir, "cannot list: " + error.message());
    const std::string name = it->path().filename().string();
    std::error_code ignored;
    if (HasPcdExtension(name) && fs::is_regular_file(it->path(), ignored)) {
      names.push_back(name);
    }
  }
  if (error) Fail(dir, "cannot list: " + error.message());
  if (names.empty()) Fail(dir, "holds no .pcd file");
  std::sort(names.begin(), names.end());

  std::vector<std::optional<Stamp>> stamps;
  stamps.reserve(names.size());
  bool all_stamped = true;
  for (const std::string& name : names) {
    stamps.push_back(FindStamp(name));
    all_stamped = all_stamped && stamps.back().has_value();
  }
  std::vector<RecordedFrame> frames(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    frames[k].path = (fs::path(dir) / names[k]).string();
    if (!all_stamped) {
      frames[k].time_s = static_cast<double>(k) / rate_hz;
      continue;
    }
    // Whole seconds and fractions apart, so that a date's 1e9 s do not eat
    // the microseconds.
    frames[k].time_s =
        static_cast<double>(stamps[k]->seconds - stamps[0]->seconds) +
        (stamps[k]->fraction - stamps[0]->fraction);
    if (k > 0 && !(frames[k].time_s > frames[k - 1].time_s)) {
      Fail(dir, "timestamps not strictly increasing: " + names[k] +
                    " is not later than " + names[k - 1]);
    }
  }
  return frames;
}

}  // namespace dsavoid
