#pragma once
/// @file Keeping freed tensor memory in the process heap.
///
/// libtorch's CPU allocator is plain malloc/free. glibc serves every block
/// above its mmap threshold (at most 32 MB) with a fresh mmap and returns it
/// on free, so each of the 20-70 MB activations a batch of 32 makes at 32^3
/// is page-faulted in and zeroed by the kernel, every layer, every step. On
/// the 2-core dev machine that was most of a training step: batch-32 training
/// 11 -> 56 samples/s and the oneDNN forward at batch 1 22 -> 6.5 ms once the
/// memory is kept (bench/model_bench measures both in one run).
///
/// No behaviour to assert (where allocations come from): measured by bench/model_bench.cc; the
/// training tests run with it (tests/model/fit.h).

namespace stowsim::model {

/// Tells glibc malloc to serve large blocks from the heap (no mmap) and not to
/// trim freed memory back to the OS, so the next step reuses the same pages.
/// Process-wide and idempotent; the price is that the peak footprint stays
/// resident until exit. A no-op on other C libraries. Train() and Predictor
/// call it.
void KeepTensorMemoryInHeap();

}  // namespace stowsim::model
