#pragma once
// This process's own peak memory and CPU time, for the benchmarks that measure each row in a forked child.
#include <sys/resource.h>

#include <fstream>
#include <string>

namespace rt::bench {

/// Peak resident memory (VmHWM) in MiB.
inline double peakMiB() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return 0;
}

/// User + system seconds of this process (RUSAGE_SELF) or of its waited-for children (RUSAGE_CHILDREN).
inline double cpuSeconds(int who = RUSAGE_SELF) {
    rusage u{};
    getrusage(who, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace rt::bench
