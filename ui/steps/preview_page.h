#pragma once
// Step 6's widgets: clip, play, timeline, speed, the joint whose weights show, and the weight tools.
// What they do to the views (the pose, the heat maps) is the window's (ui/steps/preview_actions.cpp): the page
// signals the choices and shows the window's state.
#include <functional>
#include <vector>

#include "ui/steps/step_page.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;

namespace rt::ui {

class Timeline;
class VtkViewport;
class WeightTools;

class PreviewPage : public StepPage {
    Q_OBJECT
public:
    PreviewPage(const QString& title, Document* doc, const StageWorker* worker, VtkViewport* targetView,
                std::function<int()> heatJoint, QWidget* parent = nullptr);
    Timeline* timeline() const { return m_timeline; }
    WeightTools* weightTools() const { return m_weightTools; }
    /// Fills the clip and joint lists from the source (after new inputs), "(bind pose)" and "(none)" first.
    void showInputs();
    /// The window's choices shown without signals: the clip (-1: the bind pose), playing or paused, the joint
    /// whose weights show (-1: none).
    void showClip(int clip);
    void showPlaying(bool on);
    void showHeatJoint(int joint);
    /// The playhead at `seconds` and the readout under the timeline.
    void showTime(double seconds);
    /// The chosen playback speed: 0.25 to 2 × real time.
    double speed() const;
    /// "hide prop joints": the joints that drive no vertex are left out of the joint lists.
    bool hidesPropJoints() const;
    /// The joint list without the joints that drive no vertex (`drives`: per joint, 0 or 1) while they are hidden.
    void filterPropJoints(const std::vector<char>& drives);

signals:
    void clipChosen(int clip);
    void playToggled(bool on);
    void heatJointChosen(int joint);
    void propJointsHiddenChanged(bool hidden);

private:
    QComboBox* m_clip = nullptr;
    QPushButton* m_play = nullptr;
    Timeline* m_timeline = nullptr;
    QLabel* m_timeReadout = nullptr;
    QComboBox* m_speed = nullptr;
    QComboBox* m_heatJoint = nullptr;
    QCheckBox* m_hidePropJoints = nullptr;
    WeightTools* m_weightTools = nullptr;
};

}  // namespace rt::ui
