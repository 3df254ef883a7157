#include "ui/workers/built_stages.h"

namespace rt::ui {

bool candidatesBuiltIn() {
#ifdef RT_HAVE_CANDIDATES
    return true;
#else
    return false;
#endif
}

bool correspondenceBuiltIn() {
#ifdef RT_HAVE_CORRESPONDENCE
    return true;
#else
    return false;
#endif
}

bool transferBuiltIn() {
#ifdef RT_HAVE_TRANSFER
    return true;
#else
    return false;
#endif
}

}  // namespace rt::ui
