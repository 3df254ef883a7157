// The one table of the correspondence solvers' names (core/correspondence/correspondence.h); a file of its
// own so the project-file reader (and its fuzz harness) needs none of the solvers.
#include "core/correspondence/correspondence.h"
#include "core/error.h"

namespace rt {

const std::vector<std::string>& solverNames() {
    static const std::vector<std::string> names = {"cholesky", "lbfgs", "cg", "lm"};
    return names;
}

const char* solverName(Solver solver) {
    const size_t i = static_cast<size_t>(solver);
    return i < solverNames().size() ? solverNames()[i].c_str() : "?";
}

Solver solverFromName(const std::string& name) {
    const std::vector<std::string>& names = solverNames();
    for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return static_cast<Solver>(i);
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError("<input>", "unknown solver '" + name + "' (" + list + ")");
}

}  // namespace rt
