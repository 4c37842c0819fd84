#pragma once
/// @file
/// Keeping the pages of freed per-frame buffers in the process (issue 10,
/// docs/stream.md "Memory between frames").
///
/// Every frame of the loop allocates and frees the same large buffers: the
/// depth image and its noise-free copy (1.2 MB each at 640 x 480), the
/// cloud (7.4 MB of points, 2.5 MB of pixel indices), the segmentation's
/// grids and labels. glibc's malloc serves a request above its mmap
/// threshold (128 KiB at start, raised only when such a chunk is freed)
/// with a fresh mmap, and returns the top of its heap to the kernel once
/// more than its trim threshold is free there; either way the next frame's
/// buffers are new pages, each faulted in and zeroed on first touch. That
/// cost the loop half its perception CPU (docs/performance.md, "Python:
/// dsavoid.stream against dsavoid stream").
///
/// The buffers cannot simply be kept: their sizes change with every frame
/// (the valid pixels, the clusters), Eigen matrices hold no capacity beyond
/// their size, and they live in four stages (sensor, perception, library,
/// stream). So the allocator keeps them instead: with the mmap threshold
/// fixed at kFrameMmapThreshold and the trim threshold at
/// kFrameTrimThreshold, a freed frame buffer stays in the heap and the next
/// frame reuses its pages.

#include <cstddef>

namespace dsavoid {

/// Requests up to this size come from the heap, not from mmap (glibc's
/// largest allowed value on 64-bit: 32 MiB, a 1.4-megapixel cloud).
inline constexpr std::size_t kFrameMmapThreshold = std::size_t{32} << 20;
/// Free memory kept at the top of a heap before it is returned to the
/// kernel (the process keeps at most about this much unused per arena).
inline constexpr std::size_t kFrameTrimThreshold = std::size_t{128} << 20;

/// Sets glibc's M_MMAP_THRESHOLD and M_TRIM_THRESHOLD to the values above,
/// once per process (RunStream and RunReplay call it; the settings are
/// process-wide and stay). Leaves them alone if the environment chose
/// them (MALLOC_MMAP_THRESHOLD_, MALLOC_TRIM_THRESHOLD_ or a
/// glibc.malloc tunable in GLIBC_TUNABLES), and is a no-op without glibc.
/// Returns true if the settings are in force after the call because of it
/// (also on later calls). Thread-safe.
bool KeepFrameMemory();

}  // namespace dsavoid
