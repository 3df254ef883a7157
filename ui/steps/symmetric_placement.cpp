// MainWindow's symmetric marker placement (issue 15): a picked pair also places its mirror image on both
// characters, in the same undo step. In a file of its own so that main_window.cpp does not grow.
#include <QAction>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/symmetric_markers.h"

namespace rt::ui {

const std::pair<MirrorPlane, MirrorPlane>* MainWindow::mirrorPlanes() {
    if (!m_doc->source() || !m_doc->target()) return nullptr;
    if (!m_planes)
        m_planes = std::make_shared<const std::pair<MirrorPlane, MirrorPlane>>(
            findMirrorPlane(m_doc->source()->welded.mesh), findMirrorPlane(m_doc->target()->welded.mesh));
    return m_planes.get();
}

void MainWindow::logMirrorPlanes() {
    const auto* planes = mirrorPlanes();
    if (!planes) return;
    auto describe = [](const MirrorPlane& p) {
        return tr("normal (%1, %2, %3), offset %4, mirrored surface %5 % of the diagonal off itself")
            .arg(p.normal.x(), 0, 'f', 3).arg(p.normal.y(), 0, 'f', 3).arg(p.normal.z(), 0, 'f', 3)
            .arg(p.offset, 0, 'f', 3).arg(100 * p.error, 0, 'f', 2);
    };
    log(tr("mirror plane of the source: %1").arg(describe(planes->first)));
    log(tr("mirror plane of the target: %1").arg(describe(planes->second)));
}

void MainWindow::addPickedPair(const MarkerPair& pair) {
    std::optional<MarkerPair> mirror;
    if (m_symmetric->isChecked())
        if (const auto* planes = mirrorPlanes())
            mirror = mirroredPair(pair, m_doc->source()->welded.mesh, planes->first, m_doc->target()->welded.mesh, planes->second);
    if (mirror)  // not when a pair already uses either end
        for (const MarkerPair& p : m_doc->project().markers.pairs)
            if (p.source == mirror->source || p.target == mirror->target) mirror.reset();
    const int row = m_doc->project().markers.size();
    if (mirror) {
        commands::addMarkerPairs(*m_doc, {pair, *mirror},
                                 tr("Add marker pairs %1 and %2 (mirror images)").arg(row + 1).arg(row + 2));
        log(tr("pair %1 mirrored: pair %2 (%3 ↔ %4)").arg(row + 1).arg(row + 2).arg(mirror->source).arg(mirror->target));
    } else {
        commands::addMarkerPair(*m_doc, pair);
    }
    m_doc->selectPair(row);
}

}  // namespace rt::ui
