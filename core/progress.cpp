#include "core/progress.h"

#include <algorithm>

#include "core/error.h"

namespace rt {

Progress::Progress(Sink sink, const std::atomic<bool>* cancel) : m_sink(std::move(sink)), m_cancel(cancel) {}

void Progress::update(double fraction, std::string_view step) const {
    checkCancelled();
    if (m_sink) m_sink(m_from + (m_to - m_from) * std::clamp(fraction, 0.0, 1.0), step);
}

void Progress::checkCancelled() const {
    if (isCancelled()) throw Cancelled();
}

bool Progress::isCancelled() const { return m_cancel && m_cancel->load(std::memory_order_relaxed); }

Progress Progress::cancelOnly() const { return Progress(Sink(), m_cancel); }

Progress Progress::sub(double from, double to) const {
    Progress p = *this;
    p.m_from = m_from + (m_to - m_from) * from;
    p.m_to = m_from + (m_to - m_from) * to;
    return p;
}

}  // namespace rt
