#include "ui/steps/step_page.h"

#include <QFormLayout>
#include <QLabel>
#include <QPushButton>

#include "ui/workers/stage_worker.h"

namespace rt::ui {

StepPage::StepPage(int step, const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : QWidget(parent), m_doc(doc), m_worker(worker) {
    m_form = new QFormLayout(this);
    m_form->addRow(new QLabel(QString("<b>%1. %2</b>").arg(step + 1).arg(QString(title).replace("&&", "&amp;"))));
    m_note = new QLabel;
    m_note->setWordWrap(true);
    m_form->addRow(m_note);
}

void StepPage::setNote(const QString& text) { m_note->setText(text); }
QString StepPage::note() const { return m_note->text(); }

void StepPage::addRow(QWidget* w) { m_form->insertRow(m_form->rowCount() - 1, w); }
void StepPage::addRow(QLayout* l) { m_form->insertRow(m_form->rowCount() - 1, l); }

bool StepPage::busy() const { return m_worker && m_worker->isRunning(); }

QPushButton* StepPage::makeRunButton(const QString& text) {
    m_run = new QPushButton(text);
    connect(m_run, &QPushButton::clicked, this, &StepPage::runRequested);
    return m_run;
}

void StepPage::setRunEnabled(bool ready) {
    if (m_run) m_run->setEnabled(!busy() && ready);
}

}  // namespace rt::ui
