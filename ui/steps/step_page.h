#pragma once
// The frame every wizard step page shares: "<n>. <title>" on top, the page's rows, a note row at the bottom.
#include <QWidget>

class QFormLayout;
class QLabel;
class QLayout;
class QPushButton;

namespace rt::ui {

class Document;
class StageWorker;

/// One wizard step's page. `refresh()` shows the document's state (results, what can run now);
/// `showParameters()` puts the project's settings into the page's fields without pushing them back.
class StepPage : public QWidget {
    Q_OBJECT
public:
    StepPage(int step, const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    virtual void refresh() {}
    virtual void showParameters() {}
    /// The note under the page (a stale result, a stage missing from this build).
    void setNote(const QString& text);
    QString note() const;

signals:
    /// The page's Run button (steps with a stage: candidates, correspondence, transfer).
    void runRequested();

protected:
    /// Adds a row above the note.
    void addRow(QWidget* w);
    void addRow(QLayout* l);
    bool busy() const;
    /// Makes the page's Run button (a click emits runRequested) for the page to lay out.
    QPushButton* makeRunButton(const QString& text);
    /// Run is enabled when the page says it is `ready` and no stage is running.
    void setRunEnabled(bool ready);
    Document* m_doc = nullptr;
    const StageWorker* m_worker = nullptr;

private:
    QFormLayout* m_form = nullptr;
    QLabel* m_note = nullptr;
    QPushButton* m_run = nullptr;
};

}  // namespace rt::ui
