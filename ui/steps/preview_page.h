#pragma once
// Step 6's widgets: clip, play, timeline, speed, the joint whose weights show, and the weight tools.
// What they do to the views (the pose, the heat maps) is the window's (ui/steps/preview_actions.cpp).
#include <functional>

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
    QComboBox* clip() const { return m_clip; }
    QPushButton* play() const { return m_play; }
    Timeline* timeline() const { return m_timeline; }
    QLabel* timeReadout() const { return m_timeReadout; }
    QComboBox* speed() const { return m_speed; }
    QComboBox* heatJoint() const { return m_heatJoint; }
    QCheckBox* hidePropJoints() const { return m_hidePropJoints; }
    WeightTools* weightTools() const { return m_weightTools; }
    /// Fills the clip and joint lists from the source (after new inputs), "(bind pose)" and "(none)" first.
    void showInputs();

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
