#pragma once
// Step 3: pairing markers (the picking itself is the views' and the window's; this page explains and counts)
// and suggested pairs (issue 18): "Suggest pairs" runs in the worker, the suggestions are accepted here.
#include "ui/steps/step_page.h"

class QLabel;
class QPushButton;

namespace rt::ui {

class MarkersPage : public StepPage {
    Q_OBJECT
public:
    MarkersPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    /// The half-picked pair: a source or target vertex waiting for its partner (-1: none).
    void setPending(int source, int target);
    void refresh() override;
    QPushButton* suggestButton() const { return m_suggest; }
    QPushButton* acceptButton() const { return m_accept; }
    QPushButton* acceptAllButton() const { return m_acceptAll; }

signals:
    /// "Suggest pairs": the window starts the suggestion (StageLauncher::suggestPairs).
    void suggestRequested();
    /// "Accept selected" (all = false: the table's selected rows) or "Accept all".
    void acceptRequested(bool all);

private:
    QLabel* m_summary = nullptr;
    QPushButton *m_suggest = nullptr, *m_accept = nullptr, *m_acceptAll = nullptr;
    int m_pendingSource = -1, m_pendingTarget = -1;
};

}  // namespace rt::ui
