#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <string_view>

namespace rt {

/// Progress reporting and cooperative cancellation without Qt.
/// A default-constructed Progress is silent and never cancelled. Stages call `update()` per
/// iteration or chunk; it throws `Cancelled` once the flag is set.
class Progress {
public:
    using Sink = std::function<void(double fraction, std::string_view step)>;

    Progress() = default;
    Progress(Sink sink, const std::atomic<bool>* cancel = nullptr);

    /// Reports `fraction` in [0,1] of this (sub)stage. \throws Cancelled when asked to stop.
    void update(double fraction, std::string_view step = {}) const;
    /// Throws Cancelled when asked to stop; reports nothing.
    void checkCancelled() const;
    bool isCancelled() const;
    /// The same cancellation flag without the sink: for work running beside the reporting stage (another thread).
    Progress cancelOnly() const;
    /// A nested stage whose [0,1] maps into [from, to] of this one.
    Progress sub(double from, double to) const;

private:
    Sink m_sink;
    const std::atomic<bool>* m_cancel = nullptr;
    double m_from = 0.0;
    double m_to = 1.0;
};

}  // namespace rt
