#pragma once
#include <stdexcept>
#include <string>

namespace rt {

/// Base of every error the core reports; `what()` is a complete, user-facing sentence.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad input: names the file (or "<input>") and the problem, e.g. `walker.glb: mesh 2 has no vertices`.
class InputError : public Error {
public:
    InputError(const std::string& path, const std::string& problem)
        : Error(path + ": " + problem), m_path(path), m_problem(problem) {}
    const std::string& path() const { return m_path; }
    const std::string& problem() const { return m_problem; }

private:
    std::string m_path;
    std::string m_problem;
};

/// A numerical stage failed (did not converge, singular system, ...).
class SolverError : public Error {
public:
    using Error::Error;
};

/// The user cancelled a running stage.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace rt
