#pragma once
// Step 5: the transfer's settings, the Transfer button, and placing a joint of the transferred rig by hand.
#include <array>

#include "ui/steps/step_page.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace rt::ui {

class TransferPage : public StepPage {
    Q_OBJECT
public:
    TransferPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    void refresh() override;
    void showParameters() override;
    /// The joint being placed: its index in the transferred rig, -1 if none (no rig, no editor).
    int jointBeingPlaced() const;
    /// Chooses joint `j` of the rig for placing (a bone picked in a view); ignored when out of range.
    void chooseJoint(int j);
    /// Refills the joint list from the rig and shows the chosen joint's bind position.
    void refreshJointEditor();

signals:
    /// Another joint was chosen for placing.
    void jointChosen();

private:
    void buildSettings();
    void buildJointEditor();
    void push();
    QDoubleSpinBox* m_matchDistance = nullptr;  ///< % of the target's bbox diagonal
    QDoubleSpinBox* m_matchAngle = nullptr;
    QSpinBox* m_smoothing = nullptr;
    QDoubleSpinBox* m_skinStiffness = nullptr;
    QDoubleSpinBox* m_markerPull = nullptr;
    QCheckBox* m_poseFit = nullptr;
    QComboBox* m_placeJoint = nullptr;            ///< the joint placed by hand ...
    std::array<QDoubleSpinBox*, 3> m_jointPos{};  ///< ... and its bind position
    QLabel* m_summary = nullptr;
};

}  // namespace rt::ui
