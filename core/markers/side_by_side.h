#pragma once
// Independent pieces of deterministic work side by side on threads of their own (issue 18's suggestion:
// the pose fits of several flips at once instead of one fit spread thinly over the cores).
#include <functional>

#include "core/progress.h"

namespace rt {

/// fn(i, progress) for every i in [0, n), side by side on up to `threads` threads; each thread runs its
/// OpenMP regions on itself alone. i = 0 runs on the calling thread with `progress`, the others see only its
/// cancellation. The calling thread's OpenMP thread count is restored; the first failure (by index) is
/// rethrown once all have ended. With threads <= 1 (or n <= 1) one after the other on the calling thread.
void runSideBySide(int threads, int n, const std::function<void(int, const Progress&)>& fn, const Progress& progress);

}  // namespace rt
