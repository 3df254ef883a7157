#pragma once

namespace rt {

/// Lets OpenMP run on the cores other work leaves idle (OMP_DYNAMIC: libgomp gives a parallel region at most
/// cores − the 15-minute load average threads, at least one), unless the environment sets OMP_DYNAMIC
/// itself. On a machine whose cores are busy with other processes a second thread only waits for its
/// turn (measured in docs/performance.md); the results are the same for any thread count. Applies to the
/// calling thread; the transfer's and the correspondence's entry points call it.
void useIdleCores();

}  // namespace rt
