#pragma once
// Step 6's timeline: the clip's time and frame, its keys as ticks, a loop range, frame and key stepping.
#include <QWidget>
#include <vector>

namespace rt {
struct Animation;
}

namespace rt::ui {

/// Frames per second of `clip`: from its smallest interval between keys (0 A.D.'s clips: 30), else 30.
double clipFrameRate(const Animation& clip);
/// Every key time of `clip`, sorted, without repeats (within a millisecond).
std::vector<double> clipKeyTimes(const Animation& clip);

/// A track with the clip's key times as ticks, the loop range shaded and the playhead; a click or drag
/// scrubs (signals scrubbed), Shift+drag sets the loop range. The readout says "0.450 s · frame 14 / 29".
class Timeline : public QWidget {
    Q_OBJECT
public:
    explicit Timeline(QWidget* parent = nullptr);
    /// A clip's length (seconds), frame rate and key times; duration 0: no clip (the bind pose).
    void setClip(double duration, double fps, std::vector<double> keyTimes);
    /// Moves the playhead (no signal).
    void setTime(double seconds);
    double time() const { return m_time; }
    double duration() const { return m_duration; }
    double frameRate() const { return m_fps; }
    int frame() const;
    int frameCount() const;
    /// The loop range in seconds (the whole clip unless set); playback wraps inside it.
    void setLoop(double in, double out);
    void clearLoop();
    double loopIn() const { return m_in; }
    double loopOut() const { return m_out; }
    bool hasLoop() const { return m_in > 0 || m_out < m_duration; }
    /// The time `frames` frames from the current one (on the frame grid, inside the clip).
    double steppedFrames(int frames) const;
    /// The nearest key time after (direction +1) or before (-1) the current time; the current time if none.
    double nextKey(int direction) const;
    QString readout() const;
    const std::vector<double>& keyTimes() const { return m_keys; }
    QSize sizeHint() const override;
    QSize minimumSizeHint() const override;

signals:
    void scrubStarted();
    void scrubbed(double seconds);
    void scrubFinished();
    void loopChanged();

protected:
    void paintEvent(QPaintEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;

private:
    QRect track() const;
    double timeAt(int x) const;
    int xOf(double seconds) const;
    double m_duration = 0, m_fps = 30, m_time = 0, m_in = 0, m_out = 0;
    std::vector<double> m_keys;
    bool m_dragging = false, m_loopDrag = false;
    double m_loopAnchor = 0;
};

}  // namespace rt::ui
