#pragma once
// Step 3: pairing markers (the picking itself is the views' and the window's; this page explains and counts).
#include "ui/steps/step_page.h"

class QLabel;

namespace rt::ui {

class MarkersPage : public StepPage {
    Q_OBJECT
public:
    MarkersPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    /// The half-picked pair: a source or target vertex waiting for its partner (-1: none).
    void setPending(int source, int target);
    void refresh() override;

private:
    QLabel* m_summary = nullptr;
    int m_pendingSource = -1, m_pendingTarget = -1;
};

}  // namespace rt::ui
