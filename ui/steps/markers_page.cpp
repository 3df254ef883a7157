#include "ui/steps/markers_page.h"

#include <QLabel>

#include "ui/document.h"

namespace rt::ui {

MarkersPage::MarkersPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(2, title, doc, worker, parent) {
    m_summary = new QLabel;
    m_summary->setWordWrap(true);
    auto* help = new QLabel(tr("Click a candidate in the source view, then the matching one in the target view (either order). "
                               "Ctrl+click picks any vertex. To move the selected pair's marker, press M (move mode) and click, "
                               "or Alt+click. Delete removes the selected pairs."));
    help->setObjectName("pairHelp");
    help->setWordWrap(true);
    addRow(help);
    addRow(m_summary);
}

void MarkersPage::setPending(int source, int target) {
    m_pendingSource = source;
    m_pendingTarget = target;
}

void MarkersPage::refresh() {
    QString pend;
    if (m_pendingSource >= 0) pend = tr(" — source vertex %1 waits for its target").arg(m_pendingSource);
    if (m_pendingTarget >= 0) pend = tr(" — target vertex %1 waits for its source").arg(m_pendingTarget);
    m_summary->setText(tr("%1 pairs%2").arg(m_doc->project().markers.size()).arg(pend));
}

}  // namespace rt::ui
