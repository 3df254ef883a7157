#include "ui/steps/timeline.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

#include "core/mesh/character.h"

namespace rt::ui {

std::vector<double> clipKeyTimes(const Animation& clip) {
    std::vector<double> t;
    for (const JointTrack& track : clip.tracks) {
        for (const auto& k : track.translation) t.push_back(k.time);
        for (const auto& k : track.rotation) t.push_back(k.time);
        for (const auto& k : track.scale) t.push_back(k.time);
    }
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end(), [](double a, double b) { return std::abs(a - b) < 1e-3; }), t.end());
    return t;
}

double clipFrameRate(const Animation& clip) {
    const std::vector<double> t = clipKeyTimes(clip);
    double step = 0;
    for (size_t i = 1; i < t.size(); ++i)
        if (t[i] - t[i - 1] > 1e-4 && (step == 0 || t[i] - t[i - 1] < step)) step = t[i] - t[i - 1];
    return step > 0 ? std::clamp(std::round(1.0 / step), 1.0, 240.0) : 30.0;
}

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
    setObjectName("timeline");
    setMouseTracking(false);
    setToolTip(tr("Click or drag: scrub · Shift+drag: loop range · [ ] frame step · Ctrl+[ Ctrl+] previous / next key"));
}

void Timeline::setClip(double duration, double fps, std::vector<double> keyTimes) {
    m_duration = std::max(0.0, duration);
    m_fps = fps > 0 ? fps : 30.0;
    m_keys = std::move(keyTimes);
    m_time = 0;
    m_in = 0;
    m_out = m_duration;
    update();
}

void Timeline::setTime(double seconds) {
    m_time = std::clamp(seconds, 0.0, m_duration);
    update();
}

int Timeline::frame() const { return static_cast<int>(std::lround(m_time * m_fps)); }

int Timeline::frameCount() const { return static_cast<int>(std::lround(m_duration * m_fps)) + (m_duration > 0 ? 1 : 0); }

void Timeline::setLoop(double in, double out) {
    if (out < in) std::swap(in, out);
    m_in = std::clamp(in, 0.0, m_duration);
    m_out = std::clamp(out, 0.0, m_duration);
    if (m_out - m_in < 1.0 / m_fps) m_in = 0, m_out = m_duration;  // too short to loop: the whole clip
    update();
    emit loopChanged();
}

void Timeline::clearLoop() { setLoop(0, m_duration); }

double Timeline::steppedFrames(int frames) const {
    const double f = std::lround(m_time * m_fps) + frames;
    return std::clamp(f / m_fps, 0.0, m_duration);
}

double Timeline::nextKey(int direction) const {
    if (direction > 0) {
        for (double k : m_keys)
            if (k > m_time + 1e-4) return k;
    } else {
        for (auto it = m_keys.rbegin(); it != m_keys.rend(); ++it)
            if (*it < m_time - 1e-4) return *it;
    }
    return m_time;
}

QString Timeline::readout() const {
    if (m_duration <= 0) return tr("bind pose");
    QString s = tr("%1 s · frame %2 / %3").arg(m_time, 0, 'f', 3).arg(frame()).arg(frameCount() - 1);
    if (hasLoop()) s += tr(" · loop %1–%2").arg(std::lround(m_in * m_fps)).arg(std::lround(m_out * m_fps));
    return s;
}

QSize Timeline::sizeHint() const { return {300, 30}; }
QSize Timeline::minimumSizeHint() const { return {120, 30}; }

QRect Timeline::track() const { return rect().adjusted(6, 4, -6, -4); }

double Timeline::timeAt(int x) const {
    const QRect r = track();
    if (r.width() <= 0 || m_duration <= 0) return 0;
    return std::clamp(double(x - r.left()) / r.width(), 0.0, 1.0) * m_duration;
}

int Timeline::xOf(double seconds) const {
    const QRect r = track();
    return r.left() + static_cast<int>(std::lround(m_duration > 0 ? seconds / m_duration * r.width() : 0));
}

void Timeline::paintEvent(QPaintEvent*) {
    QPainter p(this);
    const QRect r = track();
    p.fillRect(r, palette().base());
    p.setPen(palette().mid().color());
    p.drawRect(r.adjusted(0, 0, -1, -1));
    if (m_duration <= 0) return;
    if (hasLoop()) p.fillRect(QRect(QPoint(xOf(m_in), r.top()), QPoint(xOf(m_out), r.bottom())), QColor(90, 150, 230, 70));
    p.setPen(palette().text().color());
    for (double k : m_keys) p.drawLine(xOf(k), r.bottom() - 6, xOf(k), r.bottom());  // key ticks
    p.setPen(QPen(QColor(230, 90, 40), 2));
    p.drawLine(xOf(m_time), r.top(), xOf(m_time), r.bottom());  // the playhead
}

void Timeline::mousePressEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton || m_duration <= 0) return;
    m_loopDrag = e->modifiers() & Qt::ShiftModifier;
    if (m_loopDrag) {
        m_loopAnchor = timeAt(e->position().toPoint().x());
        return;
    }
    m_dragging = true;
    emit scrubStarted();
    setTime(timeAt(e->position().toPoint().x()));
    emit scrubbed(m_time);
}

void Timeline::mouseMoveEvent(QMouseEvent* e) {
    const double t = timeAt(e->position().toPoint().x());
    if (m_loopDrag) {
        m_in = std::min(m_loopAnchor, t), m_out = std::max(m_loopAnchor, t);
        update();
    } else if (m_dragging) {
        setTime(t);
        emit scrubbed(m_time);
    }
}

void Timeline::mouseReleaseEvent(QMouseEvent* e) {
    if (m_loopDrag) {
        m_loopDrag = false;
        setLoop(std::min(m_loopAnchor, timeAt(e->position().toPoint().x())), std::max(m_loopAnchor, timeAt(e->position().toPoint().x())));
    } else if (m_dragging) {
        m_dragging = false;
        emit scrubFinished();
    }
}

}  // namespace rt::ui
