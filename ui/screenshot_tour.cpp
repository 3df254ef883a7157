// The hidden `--screenshot-tour DIR` option: drives the real window through a transfer on the given
// files and saves a grab of the window after each step (used by scripts/screenshots.sh for the docs).
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QScreen>
#include <QElapsedTimer>
#include <QTableView>
#include <QThread>
#include <cstdio>

#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/steps/candidates_page.h"
#include "ui/steps/correspondence_page.h"
#include "ui/steps/timeline.h"
#include "ui/steps/weight_tools.h"
#include "ui/viewports/vtk_viewport.h"
#include "ui/workers/stage_worker.h"

namespace rt::ui {

namespace {

void settle(int ms = 300) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < ms) {
        QApplication::processEvents(QEventLoop::AllEvents, 20);
        QThread::msleep(5);
    }
}

bool waitForWorker(StageWorker* w, int timeoutMs) {
    QElapsedTimer t;
    t.start();
    while (w->isRunning() && t.elapsed() < timeoutMs) {
        QApplication::processEvents(QEventLoop::AllEvents, 20);
        QThread::msleep(10);
    }
    settle(100);
    return !w->isRunning();
}

}  // namespace

bool MainWindow::runScreenshotTour(const QString& dir, const QString& source, const QString& target, const QString& markers) {
    QDir().mkpath(dir);
    resize(1700, 1000);
    resetLayout();
    settle(500);
    int shot = 0;
    const std::function<bool(const QString&)> grabTo = [&](const QString& name) {
        settle(300);
        m_sourceView->renderNow();
        m_targetView->renderNow();
        const QString p = QDir(dir).filePath(QString("%1-%2.png").arg(++shot, 2, 10, QChar('0')).arg(name));
        // The screen's pixels: the views are native child windows, which QWidget::grab() cannot see.
        const bool ok = screen()->grabWindow(winId()).save(p);
        std::printf("%s %s\n", ok ? "saved" : "FAILED", qPrintable(p));
        return ok;
    };
    if (!loadInputs(source, target) || !waitForWorker(m_worker, 120000) || !m_doc->target()) return false;
    goToStep(0);
    if (!grabTo("load")) return false;
    goToStep(1);
    if (hasCandidatesStage()) {
        if (!runCandidates() || !waitForWorker(m_worker, 300000)) return false;
        m_candidatesPage->clusterColors()->setChecked(true);
    }
    if (!grabTo("candidates")) return false;
    m_candidatesPage->clusterColors()->setChecked(false);
    goToStep(2);
    if (!markers.isEmpty()) {
        // The landmark pairs of a marker file (what a user would have clicked; File > Import markers).
        if (!importMarkers(markers)) return false;
    } else {
        pairCandidatesByHeight();
    }
    if (m_doc->project().markers.size() > 0) m_doc->selectPair(0);
    if (!grabTo("pairs")) return false;
    goToStep(3);
    if (m_doc->project().markers.size() >= 3) {
        if (runCorrespondence() && waitForWorker(m_worker, 600000) && m_doc->project().hasCorrespondence())
            m_correspondencePage->residualHeat()->setChecked(true);
    }
    if (!grabTo("correspondence")) return false;
    m_correspondencePage->residualHeat()->setChecked(false);
    goToStep(4);
    if (hasTransferStage() && m_doc->project().hasCorrespondence()) {
        runTransfer();
        waitForWorker(m_worker, 600000);
    }
    if (!grabTo("transfer")) return false;
    goToStep(5);
    if (m_doc->source() && !m_doc->source()->character.animations.empty()) {
        setClip(0);
        setPlaybackTime(m_doc->source()->character.animations[0].duration * 0.4);
    }
    const int spine = m_doc->source() ? m_doc->source()->character.skeleton.find("spine1") : -1;
    setHeatJoint(spine >= 0 ? spine : 1);
    if (!grabTo("preview")) return false;
    setHeatJoint(-1);
    goToStep(6);
    if (!grabTo("export")) return false;
    return tourViews(grabTo);
}

void MainWindow::pairCandidatesByHeight() {
    // Pair candidates by height order: a crude stand-in for a user's choice on equally-proportioned samples.
    const auto& pc = m_doc->project();
    auto byHeight = [](const std::vector<int>& heads, const VtkViewport* v) {
        std::vector<int> h = heads;
        std::sort(h.begin(), h.end(), [v](int a, int b) { return v->weldedPosition(a).y() > v->weldedPosition(b).y(); });
        return h;
    };
    std::vector<int> s = byHeight(pc.sourceCandidates ? pc.sourceCandidates->heads : std::vector<int>{}, m_sourceView);
    std::vector<int> t = byHeight(pc.targetCandidates ? pc.targetCandidates->heads : std::vector<int>{}, m_targetView);
    const int pairs = std::min<int>({6, static_cast<int>(s.size()), static_cast<int>(t.size())});
    for (int i = 0; i < pairs; ++i) {
        const int tv = t[i * static_cast<int>(t.size()) / pairs];
        const Eigen::Vector3d x = m_targetView->weldedPosition(tv);
        int best = s.front();
        for (int c : s)
            if ((m_sourceView->weldedPosition(c) - x).norm() < (m_sourceView->weldedPosition(best) - x).norm()) best = c;
        onPicked(0, best, Qt::NoModifier);
        onPicked(1, tv, Qt::NoModifier);
    }
}

bool MainWindow::tourViews(const std::function<bool(const QString&)>& grabTo) {
    const int spine = m_doc->source() ? m_doc->source()->character.skeleton.find("spine1") : -1;
    // Issue 15's views: frame selected on a pair, then the colour views after the transfer.
    goToStep(2);
    if (m_doc->project().markers.size() > 9) {
        m_doc->selectPair(9);  // a hand: in front of the body and away from the skeleton's spine
        frameSelected();
    }
    if (!grabTo("frame-selected")) return false;
    for (auto* v : {m_sourceView, m_targetView}) v->resetView();
    goToStep(5);
    auto* sourceColoring = findChild<QComboBox*>("sourceColoring");
    auto* targetColoring = findChild<QComboBox*>("targetColoring");
    if (sourceColoring && targetColoring) {
        sourceColoring->setCurrentIndex(static_cast<int>(VtkViewport::ColorMode::Joints));
        targetColoring->setCurrentIndex(static_cast<int>(VtkViewport::ColorMode::Joints));
        if (!grabTo("dominant-joint")) return false;
        sourceColoring->setCurrentIndex(static_cast<int>(VtkViewport::ColorMode::Influences));
        targetColoring->setCurrentIndex(static_cast<int>(VtkViewport::ColorMode::Trust));
        if (!grabTo("influences-and-trust")) return false;
        sourceColoring->setCurrentIndex(0);
        targetColoring->setCurrentIndex(0);
    }
    // The timeline with a loop range, and the weight touch-up on spine1 (a smoothing step done).
    if (m_doc->source() && !m_doc->source()->character.animations.empty()) {
        setClip(0);
        const double d = m_doc->source()->character.animations[0].duration;
        m_timeline->setLoop(0.2 * d, 0.7 * d);
        setPlaybackTime(0.4 * d);
    }
    setHeatJoint(spine >= 0 ? spine : 1);
    m_weightTools->smooth();
    if (!grabTo("weights-and-timeline")) return false;
    return true;
}

}  // namespace rt::ui
