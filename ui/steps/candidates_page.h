#pragma once
// Step 2: the marker candidates (farthest-point heads of clusters) on both inputs.
#include "ui/steps/step_page.h"

class QCheckBox;
class QComboBox;
class QSpinBox;

namespace rt::ui {

class CandidatesPage : public StepPage {
    Q_OBJECT
public:
    CandidatesPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    /// "colour clusters": the views colour the candidates' clusters.
    QCheckBox* clusterColors() const { return m_clusterColors; }
    void refresh() override;
    void showParameters() override;

private:
    void push();
    QSpinBox* m_k = nullptr;
    QComboBox* m_distance = nullptr;
    QSpinBox* m_seed = nullptr;
    QCheckBox* m_clusterColors = nullptr;
};

}  // namespace rt::ui
