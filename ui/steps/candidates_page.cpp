#include "ui/steps/candidates_page.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QPushButton>
#include <QSpinBox>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/steps/page_widgets.h"
#include "ui/workers/built_stages.h"

namespace rt::ui {

CandidatesPage::CandidatesPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(1, title, doc, worker, parent) {
    m_k = new QSpinBox;
    m_k->setRange(3, 500);
    m_k->setValue(CandidateParams{}.count);
    m_distance = new QComboBox;
    m_distance->addItems({tr("geodesic"), tr("Euclidean")});
    m_seed = new QSpinBox;
    m_seed->setRange(0, 1 << 30);
    m_seed->setValue(1);
    connect(m_k, &QSpinBox::valueChanged, this, &CandidatesPage::push);
    connect(m_distance, &QComboBox::currentIndexChanged, this, &CandidatesPage::push);
    connect(m_seed, &QSpinBox::valueChanged, this, &CandidatesPage::push);
    addRow(labelledRow({{tr("k (target; source gets 2k)"), m_k}, {tr("distance"), m_distance}, {tr("seed"), m_seed}}));
    m_clusterColors = new QCheckBox(tr("colour clusters"));
    addRow(widgetRow({makeRunButton(tr("Compute candidates (Ctrl+Return)")), m_clusterColors}));
}

void CandidatesPage::push() {
    CandidateParams p;
    p.count = m_k->value();
    p.geodesic = m_distance->currentIndex() == 0;
    p.seed = static_cast<unsigned>(m_seed->value());
    commands::setCandidateParams(*m_doc, p);
}

void CandidatesPage::showParameters() {
    const CandidateParams& p = m_doc->project().candidateParams;
    const QSignalBlocker b1(m_k), b2(m_distance), b3(m_seed);
    m_k->setValue(p.count);
    m_distance->setCurrentIndex(p.geodesic ? 0 : 1);
    m_seed->setValue(static_cast<int>(p.seed));
}

void CandidatesPage::refresh() {
    const bool loaded = m_doc->source() && m_doc->target();
    setRunEnabled(loaded && candidatesBuiltIn());
    setNote(candidatesBuiltIn() ? QString() : tr("The candidate stage is not part of this build yet: Ctrl+click any vertex to pair."));
}

}  // namespace rt::ui
