#pragma once
/// @file
/// Hand-over of obstacle sets from a producer thread (perception, the world
/// model) to the control thread, which must neither allocate nor wait: a
/// lock-free triple buffer of Modulators.

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/triple_buffer.h"

namespace dsavoid {

/// A single-producer, single-consumer triple buffer of Modulator<D> (see
/// TripleBuffer for the mechanism). The producer builds a whole Modulator
/// (`Publish(Modulator<D>(obstacles, options))`, allocating on its own
/// thread); the control thread calls `Acquire()` before each evaluation.
/// Hence
/// - the consumer never waits and never allocates or frees: the Modulator
///   it gives up is destroyed later by the producer, when Publish
///   overwrites that slot;
/// - the consumer always sees a whole obstacle set (every obstacle, the
///   options and the per-obstacle scratch of one Publish), never a mix;
/// - sets published faster than the consumer acquires them are skipped:
///   Acquire returns the newest, which is what a controller wants of a
///   perceived scene.
///
/// The obstacle count may change from one set to the next (each Modulator
/// owns scratch sized for its own obstacles). Exactly one thread may call
/// Publish and exactly one (possibly another) may call Acquire and
/// current(); the Modulator that Acquire returns stays valid and unchanged
/// until that thread's next Acquire.
template <int D>
using ModulatorBuffer = TripleBuffer<Modulator<D>>;

}  // namespace dsavoid
