#include "ui/steps/markers_page.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

#include "ui/document.h"
#include "ui/steps/page_widgets.h"

namespace rt::ui {

MarkersPage::MarkersPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(2, title, doc, worker, parent) {
    m_summary = new QLabel;
    m_summary->setObjectName("pairSummary");
    m_summary->setWordWrap(true);
    auto* help = new QLabel(tr("Click a candidate in the source view, then the matching one in the target view (either order). "
                               "Ctrl+click picks any vertex. To move the selected pair's marker, press M (move mode) and click, "
                               "or Alt+click. Delete removes the selected pairs."));
    help->setObjectName("pairHelp");
    help->setWordWrap(true);
    addRow(help);
    m_suggest = namedButton(tr("Suggest pairs"), "suggestPairs",
                            tr("Propose marker pairs from the characters alone (the source posed onto the target by its "
                               "skeleton); they appear in the table as suggested, with their confidence"));
    m_accept = namedButton(tr("Accept selected"), "acceptSuggested",
                           tr("The selected suggested pairs become ordinary pairs (one undo step)"));
    m_acceptAll = namedButton(tr("Accept all"), "acceptAllSuggested",
                              tr("Every suggested pair becomes an ordinary pair (one undo step)"));
    connect(m_suggest, &QPushButton::clicked, this, &MarkersPage::suggestRequested);
    connect(m_accept, &QPushButton::clicked, this, [this] { emit acceptRequested(false); });
    connect(m_acceptAll, &QPushButton::clicked, this, [this] { emit acceptRequested(true); });
    addRow(widgetRow({m_suggest, m_accept, m_acceptAll}));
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
    int suggested = 0;
    for (const MarkerPair& p : m_doc->project().markers.pairs) suggested += p.suggested;
    const QString open = suggested > 0 ? tr(" (%1 suggested, not yet accepted: the stages use them as they are)").arg(suggested) : QString();
    m_summary->setText(tr("%1 pairs%2%3").arg(m_doc->project().markers.size()).arg(open).arg(pend));
    const bool rigged = m_doc->source() && m_doc->target() && m_doc->source()->character.isRigged();
    m_suggest->setEnabled(!busy() && rigged);
    m_accept->setEnabled(suggested > 0);
    m_acceptAll->setEnabled(suggested > 0);
}

}  // namespace rt::ui
