#pragma once
// Step 4: the dense correspondence (method, solver settings) and the residual heat map.
#include "ui/steps/step_page.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QSpinBox;

namespace rt::ui {

class CorrespondencePage : public StepPage {
    Q_OBJECT
public:
    CorrespondencePage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    QCheckBox* residualHeat() const { return m_residualHeat; }
    void refresh() override;
    void showParameters() override;

private:
    void push();
    QComboBox* m_method = nullptr;
    QComboBox* m_solver = nullptr;
    QSpinBox* m_rounds = nullptr;
    QDoubleSpinBox* m_markerWeight = nullptr;
    QCheckBox* m_residualHeat = nullptr;
};

}  // namespace rt::ui
