#pragma once
// Step 1: load the rigged source and the static target.
#include "ui/steps/step_page.h"

class QLabel;
class QPushButton;

namespace rt::ui {

class LoadPage : public StepPage {
    Q_OBJECT
public:
    LoadPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    /// File ▸ Load source/target click these.
    QPushButton* sourceButton() const { return m_source; }
    QPushButton* targetButton() const { return m_target; }
    void refresh() override;

signals:
    /// The user chose a file for `side` (0 source, 1 target).
    void loadRequested(int side, const QString& path);

private:
    QPushButton* m_source = nullptr;
    QPushButton* m_target = nullptr;
    QLabel* m_summary = nullptr;
};

}  // namespace rt::ui
