#pragma once
// Step 1: load the rigged source and the static target.
#include "ui/steps/step_page.h"

class QLabel;

namespace rt::ui {

class LoadPage : public StepPage {
    Q_OBJECT
public:
    LoadPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    /// Asks for the file of `side` (0 source, 1 target): the page's buttons and File ▸ Load source/target.
    void chooseFile(int side);
    void refresh() override;

signals:
    /// The user chose a file for `side` (0 source, 1 target).
    void loadRequested(int side, const QString& path);

private:
    QLabel* m_summary = nullptr;
};

}  // namespace rt::ui
