// MainWindow's view features (issue 15): frame selected, the colour views' vertex colours, the status bar.
// In a file of their own so that main_window.cpp does not grow.
#include <QAction>
#include <QComboBox>
#include <QLabel>
#include <QStatusBar>

#include "ui/document.h"
#include "ui/joint_colors.h"
#include "ui/main_window.h"
#include "ui/viewports/vtk_viewport.h"

namespace rt::ui {

void MainWindow::frameSelected() {
    const int pair = m_doc->selectedPair();
    const MarkerSet& markers = m_doc->project().markers;
    const int joint = m_step == 4 ? jointBeingPlaced() : m_heatJointIndex;
    for (VtkViewport* view : {m_sourceView, m_targetView}) {
        if (!view->hasSurface()) continue;
        const Eigen::MatrixX3d& J = view->skeletonJoints();
        if (pair >= 0 && pair < markers.size()) {
            const int v = view == m_sourceView ? markers.pairs[pair].source : markers.pairs[pair].target;
            view->frame(view->weldedPosition(v), 0.12 * view->meshSize());
        } else if (joint >= 0 && joint < J.rows()) {
            view->frame(J.row(joint).transpose(), 0.15 * view->meshSize());
        } else {
            view->frameAll();  // nothing selected: the whole mesh
        }
    }
}

void MainWindow::refreshJointColors() {
    using Mode = VtkViewport::ColorMode;
    const LoadedCharacter* s = m_doc->source();
    const LoadedCharacter* t = m_doc->target();
    const auto& rig = m_doc->state().transferred;
    auto setWeights = [](VtkViewport* view, const Character* c, const WeldedSurface* w) {
        std::vector<std::vector<Influence>> weights;
        if (c && w && c->isRigged()) weights = weldedWeights(*c, *w);
        view->setVertexColors(Mode::Joints, weights.empty() ? std::vector<QColor>{} : dominantJointColors(weights));
        view->setVertexColors(Mode::Influences, weights.empty() ? std::vector<QColor>{} : blendedJointColors(weights));
    };
    setWeights(m_sourceView, s ? &s->character : nullptr, s ? &s->welded : nullptr);
    const bool rigFits = rig && t && rig->vertexCount() == t->character.vertexCount();
    setWeights(m_targetView, rigFits ? rig.get() : nullptr, t ? &t->welded : nullptr);
    const auto& reliability = m_doc->state().transferReliability;
    m_targetView->setVertexColors(Mode::Trust, rigFits && reliability ? trustColors(*reliability, t->welded.mesh)
                                                                      : std::vector<QColor>{});
    m_sourceView->setVertexColors(Mode::Trust, {});
}

QString MainWindow::currentHint() const {
    const int pair = m_doc->selectedPair();
    if (m_moveMode && m_moveMode->isChecked())
        return pair >= 0 ? tr("Move mode: a click moves pair %1's marker (M ends it)").arg(pair + 1)
                         : tr("Move mode: select a pair first (M ends it)");
    if (m_pendingSource >= 0) return tr("Source vertex %1 waits: click its match in the target view").arg(m_pendingSource);
    if (m_pendingTarget >= 0) return tr("Target vertex %1 waits: click its match in the source view").arg(m_pendingTarget);
    switch (m_step) {
        case 0: return tr("Drop a rigged character on the left view and a static mesh on the right one");
        case 1: return tr("Compute the candidates (Ctrl+Return)");
        case 2: return tr("Click a candidate in each view to pair them · Ctrl+click any vertex · M move mode · . frame selected");
        case 3: return tr("Compute the correspondence (Ctrl+Return) · the residual heat map shows the fit");
        case 4: return tr("Transfer (Ctrl+Return) · Shift+click a bone: its weights · Ctrl+Shift+click: place the joint");
        case 5: return tr("Space plays · Shift+click a bone: its weights · colour views in the menus above the views");
        default: return tr("Export (Ctrl+E) · an empty path asks where");
    }
}

void MainWindow::refreshStatus() {
    if (m_statusHint) m_statusHint->setText(currentHint());
}

void MainWindow::buildStatusBar() {
    m_statusHint = new QLabel;
    m_statusHint->setObjectName("statusHint");
    statusBar()->addPermanentWidget(m_statusHint);
    statusBar()->setObjectName("statusBar");
}

}  // namespace rt::ui
