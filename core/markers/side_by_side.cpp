#include "core/markers/side_by_side.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace rt {

void runSideBySide(int threads, int n, const std::function<void(int, const Progress&)>& fn, const Progress& progress) {
    const int workers = std::min(n, threads);
    if (workers <= 1) {
        for (int i = 0; i < n; ++i) fn(i, progress);
        return;
    }
    std::vector<std::exception_ptr> errors(n);
    std::atomic<int> next{1};
    const Progress quiet = progress.cancelOnly();
    const auto run = [&](int i, const Progress& pr) {
        try {
            fn(i, pr);
        } catch (...) {
            errors[i] = std::current_exception();
        }
    };
    const auto rest = [&] {
        for (int i; (i = next++) < n;) run(i, quiet);
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w)
        pool.emplace_back([&] {
            omp_set_num_threads(1);
            rest();
        });
    const int before = omp_get_max_threads();
    omp_set_num_threads(1);
    run(0, progress);
    rest();
    omp_set_num_threads(before);
    for (auto& t : pool) t.join();
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace rt
