#pragma once
/// @file
/// A CPU depth renderer (Embree 3 ray casting; Embree stays in the .cc):
/// triangle meshes are added once each as a prototype (one Embree geometry
/// per distinct mesh) and placed as instances whose poses change per frame
/// (rtcSetGeometryTransform + rtcCommitScene: a cheap rebuild of the top
/// level only). One primary ray per pixel through the pixel centre, in the
/// optical frame ((u - cx) / fx, (v - cy) / fy, 1), so that the hit
/// distance t is the depth z itself. Tiles of the image are spread over
/// threads (TBB); within a tile, rays go as single rays, packets of 4, 8 or
/// 16, or a stream (rtcIntersect1M), see RayMode.
///
/// StreamSceneRenderer puts a stream scene (io/stream_scene.h) in one: its
/// objects as instances, posed and shown or hidden at a time t, and renders
/// the camera's frames with its sensor model (depth_camera.h).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/geometry/mesh.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/sensor/depth_camera.h"

namespace dsavoid {

/// How rays are handed to Embree.
enum class RayMode {
  kSingle,    ///< rtcIntersect1 per pixel.
  kPacket4,   ///< rtcIntersect4 on 2x2 pixel blocks.
  kPacket8,   ///< rtcIntersect8 on 4x2 pixel blocks.
  kPacket16,  ///< rtcIntersect16 on 4x4 pixel blocks.
  kStream,    ///< rtcIntersect1M on a whole tile.
};

/// The name of a RayMode: "single", "packet4", "packet8", "packet16",
/// "stream".
const char* RayModeName(RayMode mode);

/// How DepthRenderer works.
struct DepthRenderOptions {
  RayMode mode = RayMode::kPacket16;
  /// Threads (>= 0): 0 uses TBB's default (every core), else at most this
  /// many.
  int threads = 0;
  /// Square tile edge in pixels, a multiple of 4 in [4, 256].
  int tile = 16;
  /// Fill DepthImage::labels with the instance seen at each pixel.
  bool labels = false;

  /// True if threads >= 0 and tile is a multiple of 4 in [4, 256];
  /// otherwise `why` (if non-null) names the bad field.
  bool IsValid(std::string* why) const;
};

/// Renders depth images of instanced triangle meshes. Not thread-safe: one
/// thread calls it (it uses several internally).
class DepthRenderer {
 public:
  /// @throws std::invalid_argument unless intrinsics and options are valid,
  ///   std::runtime_error if Embree cannot start.
  DepthRenderer(const CameraIntrinsics& intrinsics,
                const DepthRenderOptions& options = {});
  ~DepthRenderer();
  DepthRenderer(const DepthRenderer&) = delete;
  DepthRenderer& operator=(const DepthRenderer&) = delete;

  /// Adds a prototype mesh (in its object frame O, metres); returns its id.
  /// @throws std::invalid_argument for a mesh without triangles, with a
  ///   non-finite vertex or an index out of range.
  int AddMesh(const Mesh& mesh_O);

  /// Places a new instance of prototype `mesh` (at the identity, visible);
  /// returns its id (0, 1, ... in order), the label of its pixels.
  /// @throws std::invalid_argument for an unknown mesh id.
  int AddInstance(int mesh);

  /// Sets the pose X_WO of an instance (takes effect at the next Render).
  /// @throws std::invalid_argument for an unknown instance or a non-finite
  ///   pose.
  void SetInstancePose(int instance, const Eigen::Isometry3d& X_WO);

  /// Shows or hides an instance.
  /// @throws std::invalid_argument for an unknown instance.
  void SetInstanceVisible(int instance, bool visible);

  /// Rebuilds the top level of the scene if an instance changed (Render
  /// does it too); separate so that the update can be timed.
  void Commit();

  /// Renders the exact depth seen from X_WC (NaN where nothing is hit) into
  /// `image` (resized if needed, so a reused image allocates nothing).
  /// @throws std::invalid_argument for a non-finite pose.
  void Render(const Eigen::Isometry3d& X_WC, DepthImage* image);
  DepthImage Render(const Eigen::Isometry3d& X_WC);

  int mesh_count() const;
  int instance_count() const;
  /// Triangles of the prototypes (each counted once).
  std::int64_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A stream scene in a DepthRenderer: one prototype per distinct object
/// mesh (equal meshes shared), one instance per object (instance id =
/// object index). Keeps its own copy of the scene.
class StreamSceneRenderer {
 public:
  /// @throws std::invalid_argument if the scene's camera or the options are
  ///   invalid (a scene from LoadStreamScene always has a valid camera).
  explicit StreamSceneRenderer(const StreamScene& scene,
                               const DepthRenderOptions& options = {});
  ~StreamSceneRenderer();

  /// Poses the objects at time t (s), hides those not present and commits.
  void SetTime(double t);

  /// The exact depth at the time last set.
  void RenderExact(DepthImage* image);

  /// The scene at time t (s), passed through the sensor model with the
  /// random draws of `noise_seed`.
  /// @throws std::invalid_argument for a non-finite t.
  void Render(double t, std::uint64_t noise_seed, DepthImage* image);

  /// Frame k of the camera: Render(FrameTime(k), FrameSeed(k)).
  /// @throws std::invalid_argument if frame < 0.
  void RenderFrame(int frame, DepthImage* image);
  DepthImage RenderFrame(int frame);

  /// The noise seed of frame k: a mix of the scene's seed and k.
  std::uint64_t FrameSeed(int frame) const;

  /// Exposure time of frame k, s: k / camera rate.
  double FrameTime(int frame) const;
  /// Frames in the scene's duration: floor(duration * rate) + 1.
  int FrameCount() const;

  const DepthCamera& camera() const { return camera_; }
  const DepthRenderer& renderer() const { return renderer_; }

 private:
  StreamScene scene_;
  DepthCamera camera_;
  DepthRenderer renderer_;
};

}  // namespace dsavoid
