#pragma once
// Where the benchmarks find the shared real data: $DSAVOID_DATA, else
// ../shared/data next to the source tree.

#include <cstdlib>
#include <filesystem>
#include <string>

namespace dsavoid {

// <data>/pcd/table_scene_mug_stereo_textured.pcd.
inline std::string TableScenePath() {
  const char* env = std::getenv("DSAVOID_DATA");
  const std::filesystem::path data =
      env != nullptr && *env != '\0'
          ? std::filesystem::path(env)
          : std::filesystem::path(__FILE__).parent_path() / ".." / ".." /
                "shared" / "data";
  return (data / "pcd" / "table_scene_mug_stereo_textured.pcd").string();
}

}  // namespace dsavoid
