#include "dsavoid/sensor/depth_renderer.h"

#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "sensor/random_stream.h"

namespace dsavoid {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Embree wants flush-to-zero and denormals-are-zero on its threads; they
// are restored afterwards so that other work on TBB's threads is unchanged.
class ScopedFlushToZero {
 public:
  ScopedFlushToZero() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040); }
  ~ScopedFlushToZero() { _mm_setcsr(saved_); }

 private:
  unsigned int saved_;
};

// 3x4 column-major transform of X (Embree's RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR).
void ToEmbree(const Eigen::Isometry3d& X, float out[12]) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 3; ++r) out[3 * c + r] = static_cast<float>(X(r, c));
  }
}

// Mesh equality (same vertices and triangles, exactly).
bool SameMesh(const Mesh& a, const Mesh& b) {
  return a.vertices.cols() == b.vertices.cols() &&
         a.triangles.cols() == b.triangles.cols() && a.vertices == b.vertices &&
         a.triangles == b.triangles;
}

}  // namespace

const char* RayModeName(RayMode mode) {
  switch (mode) {
    case RayMode::kSingle:
      return "single";
    case RayMode::kPacket4:
      return "packet4";
    case RayMode::kPacket8:
      return "packet8";
    case RayMode::kPacket16:
      return "packet16";
    case RayMode::kStream:
      return "stream";
  }
  return "unknown";
}

bool DepthRenderOptions::IsValid(std::string* why) const {
  if (threads < 0) {
    if (why != nullptr) {
      *why = "threads must be >= 0, got " + std::to_string(threads);
    }
    return false;
  }
  if (tile < 4 || tile > 256 || tile % 4 != 0) {
    if (why != nullptr) {
      *why = "tile must be a multiple of 4 in [4, 256], got " +
             std::to_string(tile);
    }
    return false;
  }
  return true;
}

struct DepthRenderer::Impl {
  CameraIntrinsics intrinsics;
  DepthRenderOptions options;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> prototypes;
  std::vector<RTCGeometry> instances;
  std::vector<bool> visible;
  std::int64_t triangles = 0;
  bool dirty = true;
  tbb::task_arena arena;
  tbb::enumerable_thread_specific<std::vector<RTCRayHit>> stream_buffers;

  // Camera of the frame being rendered.
  Eigen::Vector3f origin_W;
  Eigen::Matrix3f R_WC;

  ~Impl() {
    for (RTCGeometry g : instances) rtcReleaseGeometry(g);
    for (RTCScene s : prototypes) rtcReleaseScene(s);
    if (top != nullptr) rtcReleaseScene(top);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  // The optical-frame ray through pixel (col, row), turned into W; its
  // z component in C is 1, so the hit distance is the depth.
  Eigen::Vector3f Direction(int col, int row) const {
    const Eigen::Vector3f d_C(
        static_cast<float>((col - intrinsics.cx) / intrinsics.fx),
        static_cast<float>((row - intrinsics.cy) / intrinsics.fy), 1.0f);
    return R_WC * d_C;
  }

  // The primary ray of pixel (col, row), with no hit yet.
  void SetRay(int col, int row, unsigned id, RTCRayHit* rh) const {
    const Eigen::Vector3f d = Direction(col, row);
    rh->ray.org_x = origin_W.x();
    rh->ray.org_y = origin_W.y();
    rh->ray.org_z = origin_W.z();
    rh->ray.tnear = 0.0f;
    rh->ray.dir_x = d.x();
    rh->ray.dir_y = d.y();
    rh->ray.dir_z = d.z();
    rh->ray.time = 0.0f;
    rh->ray.tfar = kInf;
    rh->ray.mask = 0xFFFFFFFFu;
    rh->ray.id = id;
    rh->ray.flags = 0;
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }

  void Store(DepthImage* image, int col, int row, unsigned geom_id, float tfar,
             unsigned inst_id) const {
    const int index = row * intrinsics.width + col;
    const bool hit = geom_id != RTC_INVALID_GEOMETRY_ID;
    image->depth_m[index] = hit ? tfar : kNaN;
    if (options.labels) {
      image->labels[index] = hit ? static_cast<std::int32_t>(inst_id) : -1;
    }
  }

  void TileSingle(int c0, int r0, int c1, int r1, DepthImage* image) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int row = r0; row < r1; ++row) {
      for (int col = c0; col < c1; ++col) {
        RTCRayHit rh;
        SetRay(col, row, 0, &rh);
        rtcIntersect1(top, &context, &rh);
        Store(image, col, row, rh.hit.geomID, rh.ray.tfar, rh.hit.instID[0]);
      }
    }
  }

  // Packets of N = BW x BH rays.
  template <int N, int BW, int BH, typename RayHitN, typename Intersect>
  void TilePackets(int c0, int r0, int c1, int r1, DepthImage* image,
                   Intersect intersect) const {
    static_assert(N == BW * BH, "packet size");
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int br = r0; br < r1; br += BH) {
      for (int bc = c0; bc < c1; bc += BW) {
        alignas(64) int valid[N];
        RayHitN rh;
        for (int i = 0; i < N; ++i) {
          const int col = bc + i % BW;
          const int row = br + i / BW;
          valid[i] = (col < c1 && row < r1) ? -1 : 0;
          const Eigen::Vector3f d = Direction(col, row);
          rh.ray.org_x[i] = origin_W.x();
          rh.ray.org_y[i] = origin_W.y();
          rh.ray.org_z[i] = origin_W.z();
          rh.ray.tnear[i] = 0.0f;
          rh.ray.dir_x[i] = d.x();
          rh.ray.dir_y[i] = d.y();
          rh.ray.dir_z[i] = d.z();
          rh.ray.time[i] = 0.0f;
          rh.ray.tfar[i] = kInf;
          rh.ray.mask[i] = 0xFFFFFFFFu;
          rh.ray.id[i] = static_cast<unsigned>(i);
          rh.ray.flags[i] = 0;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        intersect(valid, top, &context, &rh);
        for (int i = 0; i < N; ++i) {
          if (valid[i] == 0) continue;
          Store(image, bc + i % BW, br + i / BW, rh.hit.geomID[i],
                rh.ray.tfar[i], rh.hit.instID[0][i]);
        }
      }
    }
  }

  void TileStream(int c0, int r0, int c1, int r1, DepthImage* image) {
    std::vector<RTCRayHit>& rays = stream_buffers.local();
    const int n = (c1 - c0) * (r1 - r0);
    if (static_cast<int>(rays.size()) < n) rays.resize(n);
    int k = 0;
    for (int row = r0; row < r1; ++row) {
      for (int col = c0; col < c1; ++col, ++k) {
        SetRay(col, row, static_cast<unsigned>(k), &rays[k]);
      }
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect1M(top, &context, rays.data(), static_cast<unsigned>(n),
                   sizeof(RTCRayHit));
    k = 0;
    for (int row = r0; row < r1; ++row) {
      for (int col = c0; col < c1; ++col, ++k) {
        Store(image, col, row, rays[k].hit.geomID, rays[k].ray.tfar,
              rays[k].hit.instID[0]);
      }
    }
  }

  void RenderTile(int c0, int r0, int c1, int r1, DepthImage* image) {
    switch (options.mode) {
      case RayMode::kSingle:
        TileSingle(c0, r0, c1, r1, image);
        break;
      case RayMode::kPacket4:
        TilePackets<4, 2, 2, RTCRayHit4>(c0, r0, c1, r1, image, &rtcIntersect4);
        break;
      case RayMode::kPacket8:
        TilePackets<8, 4, 2, RTCRayHit8>(c0, r0, c1, r1, image, &rtcIntersect8);
        break;
      case RayMode::kPacket16:
        TilePackets<16, 4, 4, RTCRayHit16>(c0, r0, c1, r1, image,
                                           &rtcIntersect16);
        break;
      case RayMode::kStream:
        TileStream(c0, r0, c1, r1, image);
        break;
    }
  }

  void CommitIfDirty() {
    if (!dirty) return;
    ScopedFlushToZero ftz;
    rtcCommitScene(top);
    dirty = false;
  }

  void CheckInstance(int instance, const char* function) const {
    if (instance < 0 || instance >= static_cast<int>(instances.size())) {
      throw std::invalid_argument(std::string("DepthRenderer::") + function +
                                  ": no instance " + std::to_string(instance) +
                                  " (there are " +
                                  std::to_string(instances.size()) + ")");
    }
  }
};

DepthRenderer::DepthRenderer(const CameraIntrinsics& intrinsics,
                             const DepthRenderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!intrinsics.IsValid(&why)) {
    throw std::invalid_argument("DepthRenderer: intrinsics: " + why);
  }
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("DepthRenderer: options: " + why);
  }
  impl_->intrinsics = intrinsics;
  impl_->options = options;
  if (options.threads > 0) impl_->arena.initialize(options.threads);
  impl_->device = rtcNewDevice(nullptr);
  if (impl_->device == nullptr) {
    throw std::runtime_error("DepthRenderer: Embree device: error " +
                             std::to_string(rtcGetDeviceError(nullptr)));
  }
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(impl_->top, RTC_BUILD_QUALITY_LOW);
}

DepthRenderer::~DepthRenderer() = default;

int DepthRenderer::AddMesh(const Mesh& mesh_O) {
  const int nv = static_cast<int>(mesh_O.vertices.cols());
  const int nt = static_cast<int>(mesh_O.triangles.cols());
  if (nt == 0)
    throw std::invalid_argument("DepthRenderer::AddMesh: no triangles");
  if (!mesh_O.vertices.allFinite()) {
    throw std::invalid_argument(
        "DepthRenderer::AddMesh: vertices must be finite");
  }
  if (mesh_O.triangles.minCoeff() < 0 || mesh_O.triangles.maxCoeff() >= nv) {
    throw std::invalid_argument(
        "DepthRenderer::AddMesh: a triangle index is outside [0, " +
        std::to_string(nv) + ")");
  }
  RTCGeometry geometry =
      rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                              RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  unsigned* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                              RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  for (int i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) {
      vertices[3 * i + k] = static_cast<float>(mesh_O.vertices(k, i));
    }
  }
  for (int t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      indices[3 * t + k] = static_cast<unsigned>(mesh_O.triangles(k, t));
    }
  }
  rtcCommitGeometry(geometry);
  RTCScene prototype = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(prototype, RTC_BUILD_QUALITY_HIGH);
  rtcAttachGeometry(prototype, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(prototype);
  impl_->prototypes.push_back(prototype);
  impl_->triangles += nt;
  return static_cast<int>(impl_->prototypes.size()) - 1;
}

int DepthRenderer::AddInstance(int mesh) {
  if (mesh < 0 || mesh >= static_cast<int>(impl_->prototypes.size())) {
    throw std::invalid_argument("DepthRenderer::AddInstance: no mesh " +
                                std::to_string(mesh));
  }
  RTCGeometry instance =
      rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(instance, impl_->prototypes[mesh]);
  rtcSetGeometryTimeStepCount(instance, 1);
  float xfm[12];
  ToEmbree(Eigen::Isometry3d::Identity(), xfm);
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(instance);
  const unsigned id = static_cast<unsigned>(impl_->instances.size());
  rtcAttachGeometryByID(impl_->top, instance, id);
  impl_->instances.push_back(instance);
  impl_->visible.push_back(true);
  impl_->dirty = true;
  return static_cast<int>(id);
}

void DepthRenderer::SetInstancePose(int instance,
                                    const Eigen::Isometry3d& X_WO) {
  impl_->CheckInstance(instance, "SetInstancePose");
  if (!X_WO.matrix().allFinite()) {
    throw std::invalid_argument(
        "DepthRenderer::SetInstancePose: the pose must be finite");
  }
  float xfm[12];
  ToEmbree(X_WO, xfm);
  RTCGeometry g = impl_->instances[instance];
  rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(g);
  impl_->dirty = true;
}

void DepthRenderer::SetInstanceVisible(int instance, bool visible) {
  impl_->CheckInstance(instance, "SetInstanceVisible");
  if (impl_->visible[instance] == visible) return;
  RTCGeometry g = impl_->instances[instance];
  if (visible) {
    rtcEnableGeometry(g);
  } else {
    rtcDisableGeometry(g);
  }
  impl_->visible[instance] = visible;
  impl_->dirty = true;
}

void DepthRenderer::Render(const Eigen::Isometry3d& X_WC, DepthImage* image) {
  if (!X_WC.matrix().allFinite()) {
    throw std::invalid_argument("DepthRenderer::Render: X_WC must be finite");
  }
  Impl& impl = *impl_;
  const int w = impl.intrinsics.width;
  const int h = impl.intrinsics.height;
  image->width = w;
  image->height = h;
  image->depth_m.resize(static_cast<size_t>(w) * h);
  if (impl.options.labels) {
    image->labels.resize(static_cast<size_t>(w) * h);
  } else {
    image->labels.clear();
  }
  impl.origin_W = X_WC.translation().cast<float>();
  impl.R_WC = X_WC.linear().cast<float>();
  const int tile = impl.options.tile;
  const int tiles_x = (w + tile - 1) / tile;
  const int tiles_y = (h + tile - 1) / tile;
  const auto run = [&] {
    impl.CommitIfDirty();
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
                      [&](const tbb::blocked_range<int>& range) {
                        ScopedFlushToZero ftz;
                        for (int t = range.begin(); t < range.end(); ++t) {
                          const int c0 = (t % tiles_x) * tile;
                          const int r0 = (t / tiles_x) * tile;
                          impl.RenderTile(c0, r0, std::min(c0 + tile, w),
                                          std::min(r0 + tile, h), image);
                        }
                      });
  };
  if (impl.options.threads > 0) {
    impl.arena.execute(run);
  } else {
    run();
  }
}

void DepthRenderer::Commit() {
  if (impl_->options.threads > 0) {
    impl_->arena.execute([&] { impl_->CommitIfDirty(); });
  } else {
    impl_->CommitIfDirty();
  }
}

DepthImage DepthRenderer::Render(const Eigen::Isometry3d& X_WC) {
  DepthImage image;
  Render(X_WC, &image);
  return image;
}

int DepthRenderer::mesh_count() const {
  return static_cast<int>(impl_->prototypes.size());
}

int DepthRenderer::instance_count() const {
  return static_cast<int>(impl_->instances.size());
}

std::int64_t DepthRenderer::triangle_count() const { return impl_->triangles; }

namespace {

CameraIntrinsics CheckedIntrinsics(const DepthCamera& camera) {
  std::string why;
  if (!camera.IsValid(&why)) {
    throw std::invalid_argument("StreamSceneRenderer: camera: " + why);
  }
  return camera.intrinsics;
}

}  // namespace

StreamSceneRenderer::StreamSceneRenderer(const StreamScene& scene,
                                         const DepthRenderOptions& options)
    : scene_(scene),
      camera_(DepthCameraFromSpec(scene.camera)),
      renderer_(CheckedIntrinsics(camera_), options) {
  // One prototype per distinct mesh.
  std::vector<int> prototype_of;
  for (size_t i = 0; i < scene_.objects.size(); ++i) {
    int prototype = -1;
    for (size_t j = 0; j < i && prototype < 0; ++j) {
      if (SameMesh(scene_.objects[j].mesh, scene_.objects[i].mesh)) {
        prototype = prototype_of[j];
      }
    }
    if (prototype < 0) prototype = renderer_.AddMesh(scene_.objects[i].mesh);
    prototype_of.push_back(prototype);
    renderer_.AddInstance(prototype);
  }
  SetTime(0.0);
}

StreamSceneRenderer::~StreamSceneRenderer() = default;

void StreamSceneRenderer::SetTime(double t) {
  for (size_t i = 0; i < scene_.objects.size(); ++i) {
    const StreamObject& object = scene_.objects[i];
    const int id = static_cast<int>(i);
    const bool present = IsPresent(object, t);
    renderer_.SetInstanceVisible(id, present);
    if (present) renderer_.SetInstancePose(id, ObjectPose(object, t));
  }
  renderer_.Commit();
}

void StreamSceneRenderer::RenderExact(DepthImage* image) {
  renderer_.Render(camera_.X_WC, image);
}

void StreamSceneRenderer::RenderFrame(int frame, DepthImage* image) {
  if (frame < 0) {
    throw std::invalid_argument(
        "StreamSceneRenderer::RenderFrame: frame must "
        "be >= 0, got " +
        std::to_string(frame));
  }
  Render(FrameTime(frame), FrameSeed(frame), image);
}

void StreamSceneRenderer::Render(double t, std::uint64_t noise_seed,
                                 DepthImage* image) {
  if (!std::isfinite(t)) {
    throw std::invalid_argument(
        "StreamSceneRenderer::Render: t must be finite, got " +
        std::to_string(t));
  }
  SetTime(t);
  RenderExact(image);
  ApplyDepthNoise(camera_, noise_seed, image);
}

std::uint64_t StreamSceneRenderer::FrameSeed(int frame) const {
  return RandomStream::Mix(scene_.seed * 0x9E3779B97F4A7C15ull +
                           static_cast<std::uint64_t>(frame));
}

DepthImage StreamSceneRenderer::RenderFrame(int frame) {
  DepthImage image;
  RenderFrame(frame, &image);
  return image;
}

double StreamSceneRenderer::FrameTime(int frame) const {
  return frame / scene_.camera.rate;
}

int StreamSceneRenderer::FrameCount() const {
  return static_cast<int>(std::floor(scene_.duration * scene_.camera.rate)) + 1;
}

}  // namespace dsavoid
