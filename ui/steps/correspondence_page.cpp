#include "ui/steps/correspondence_page.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QPushButton>
#include <QSpinBox>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/steps/page_widgets.h"
#include "ui/workers/built_stages.h"

namespace rt::ui {

CorrespondencePage::CorrespondencePage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(3, title, doc, worker, parent) {
    m_method = new QComboBox;
    m_method->addItem(tr("closest point after marker alignment (baseline)"), "closest");
    if (correspondenceBuiltIn()) m_method->insertItem(0, tr("fitted (fair, fit, read back)"), "fitted");
    m_solver = new QComboBox;
    for (const std::string& name : solverNames()) m_solver->addItem(QString::fromStdString(name));
    m_rounds = new QSpinBox;
    m_rounds->setRange(1, 1000);
    m_rounds->setValue(CorrespondenceParams{}.fairingRounds);
    m_markerWeight = new QDoubleSpinBox;
    m_markerWeight->setRange(1, 1e7);
    m_markerWeight->setDecimals(0);
    m_markerWeight->setValue(CorrespondenceParams{}.markerWeight);
    connect(m_method, &QComboBox::currentIndexChanged, this, &CorrespondencePage::push);
    connect(m_solver, &QComboBox::currentIndexChanged, this, &CorrespondencePage::push);
    connect(m_rounds, &QSpinBox::valueChanged, this, &CorrespondencePage::push);
    connect(m_markerWeight, &QDoubleSpinBox::valueChanged, this, &CorrespondencePage::push);
    addRow(labelledRow({{tr("method"), m_method}}));
    addRow(labelledRow({{tr("solver"), m_solver}, {tr("rounds"), m_rounds}, {tr("marker weight"), m_markerWeight}}));
    m_residualHeat = new QCheckBox(tr("residual heat map"));
    m_residualHeat->setObjectName("residualHeat");
    addRow(widgetRow({makeRunButton(tr("Compute correspondence (Ctrl+Return)")), m_residualHeat}));
}

void CorrespondencePage::push() {
    CorrespondenceParams p;
    p.solver = static_cast<Solver>(m_solver->currentIndex());
    p.fairingRounds = m_rounds->value();
    p.markerWeight = m_markerWeight->value();
    commands::setCorrespondenceParams(*m_doc, p, m_method->currentData().toString().toStdString());
}

void CorrespondencePage::showParameters() {
    const Project& p = m_doc->project();
    const QSignalBlocker b0(m_method), b1(m_solver), b2(m_rounds), b3(m_markerWeight);
    const int mi = m_method->findData(QString::fromStdString(p.correspondenceMethod));
    if (mi >= 0) m_method->setCurrentIndex(mi);
    m_solver->setCurrentIndex(static_cast<int>(p.correspondenceParams.solver));
    m_rounds->setValue(p.correspondenceParams.fairingRounds);
    m_markerWeight->setValue(p.correspondenceParams.markerWeight);
}

void CorrespondencePage::refresh() {
    const bool loaded = m_doc->source() && m_doc->target();
    setRunEnabled(loaded && m_doc->project().markers.size() >= 3);
    setNote((m_doc->isStale(Stage::Correspondence) ? tr("Result is stale. ") : QString()) +
            (correspondenceBuiltIn() ? QString() : tr("The fitted correspondence is not part of this build yet: the closest-point baseline is used.")));
}

}  // namespace rt::ui
