#include "core/correspondence/threads.h"

#include <omp.h>

#include <cstdlib>

namespace rt {

void useIdleCores() {
    static const bool fromEnvironment = std::getenv("OMP_DYNAMIC") != nullptr;
    if (!fromEnvironment) omp_set_dynamic(1);
}

}  // namespace rt
