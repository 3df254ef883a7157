#include "ui/main_window.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QFileInfo>
#include <QItemSelectionModel>
#include <QLabel>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QStackedWidget>
#include <QStatusBar>
#include <QTableView>
#include <QTime>
#include <QTimer>
#include <QToolButton>
#include <QUndoStack>
#include <algorithm>
#include <cmath>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/help_text.h"
#include "ui/models/marker_colors.h"
#include "ui/models/marker_table_model.h"
#include "ui/panels/character_panel.h"
#include "ui/skinned_positions.h"
#include "ui/steps/candidates_page.h"
#include "ui/steps/correspondence_page.h"
#include "ui/steps/export_page.h"
#include "ui/steps/load_page.h"
#include "ui/steps/markers_page.h"
#include "ui/steps/preview_page.h"
#include "ui/steps/timeline.h"
#include "ui/steps/transfer_page.h"
#include "ui/steps/weight_tools.h"
#include "ui/surface_of.h"
#include "ui/symmetric_markers.h"
#include "ui/viewports/vtk_viewport.h"
#include "ui/workers/built_stages.h"
#include "ui/workers/stage_launcher.h"
#include "ui/workers/stage_worker.h"

namespace rt::ui {

namespace {

const char* kStepTitles[MainWindow::kStepCount] = {"Load", "Candidates", "Pair markers", "Correspondence",
                                                  "Skeleton && skin", "Preview", "Export"};

}  // namespace

QString MainWindow::stepTitle(int step) { return tr(kStepTitles[step]); }

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setObjectName("MainWindow");
    m_doc = new Document(this);
    m_worker = new StageWorker(this);
    m_launcher = new StageLauncher(m_doc, m_worker, this);
    connect(m_launcher, &StageLauncher::message, this, &MainWindow::log);
    m_markerModel = new MarkerTableModel(m_doc, this);
    m_sourceSkin = std::make_unique<SkinnedPositions>();
    m_targetSkin = std::make_unique<SkinnedPositions>();
    buildUi();
    buildMenus();
    buildPlayMenu();
    buildStatusBar();
    connectDocument();
    connectWorker();

    m_autosave = new QTimer(this);
    m_autosave->setInterval(3 * 60 * 1000);
    connect(m_autosave, &QTimer::timeout, this, &MainWindow::autosave);
    m_autosave->start();
    m_playTimer = new QTimer(this);
    m_playTimer->setInterval(15);  // frames as fast as the views draw them; the clip runs in real time
    connect(m_playTimer, &QTimer::timeout, this, &MainWindow::playTick);

    QSettings settings;
    m_defaultState = saveState();
    resetLayout();
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
    refreshViews();
    refreshTitle();
    goToStep(0);
}

void MainWindow::connectDocument() {
    // A replaced character may reuse an address: the playback skins are flattened again.
    for (auto signal : {&Document::inputsChanged, &Document::correspondenceChanged, &Document::transferChanged})
        connect(m_doc, signal, this, [this] { m_sourceSkin->invalidate(), m_targetSkin->invalidate(); });
    connect(m_doc, &Document::inputsChanged, this, [this] {
        m_pendingSource = m_pendingTarget = -1;
        m_planes.reset();
        refreshViews();
    });
    connect(m_doc, &Document::markersChanged, this, &MainWindow::refreshMarkers);
    connect(m_doc, &Document::selectionChanged, this, [this](int row) {
        refreshMarkers();
        // The pair alone (selectRow would add to the selection while Ctrl is held, as it is for a Ctrl+click pick).
        if (row >= 0 && (m_markerTable->currentIndex().row() != row || m_markerTable->selectionModel()->selectedRows().size() != 1))
            m_markerTable->selectionModel()->setCurrentIndex(m_markerModel->index(row, 0),
                                                             QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
    });
    connect(m_doc, &Document::candidatesChanged, this, &MainWindow::refreshCandidates);
    connect(m_doc, &Document::correspondenceChanged, this, [this] {
        refreshHeat();
        refreshStepBar();
        applyPose();  // step 4 shows the posed source
    });
    connect(m_doc, &Document::transferChanged, this, [this] {
        m_targetPanel->setCharacter(m_doc->target(), {}, m_doc->state().transferred.get());  // the rig's skeleton and clips
        refreshJointEditor();
        refreshSkeletons();
        refreshHeat();
        refreshJointColors();
        refreshPropJoints();
        applyPose();
    });
    connect(m_doc, &Document::staleChanged, this, &MainWindow::refreshStepBar);
    connect(m_doc, &Document::parametersChanged, this, [this] {
        for (StepPage* page : m_stepPages) page->showParameters();
    });
    connect(m_doc->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::refreshTitle);
    connect(m_doc, &Document::filePathChanged, this, &MainWindow::refreshTitle);
}

void MainWindow::connectWorker() {
    connect(m_worker, &StageWorker::started, this, [this](const QString& s) {
        log(tr("%1: started").arg(s));
        m_progress->setValue(0);
        m_progressLabel->setText(s);
        m_cancel->setEnabled(true);
        refreshStepBar();
    });
    connect(m_worker, &StageWorker::progress, this, [this](const QString& s, double f, const QString& step) {
        m_progress->setValue(static_cast<int>(f * 1000));
        m_progressLabel->setText(step.isEmpty() ? s : s + ": " + step);
    });
    connect(m_worker, &StageWorker::finished, this, [this](const QString& s, double ms) {
        log(tr("%1: finished in %2 ms").arg(s).arg(ms, 0, 'f', 0));
        m_progress->setValue(1000);
        m_progressLabel->setText(tr("%1 done").arg(s));
        m_cancel->setEnabled(false);
        refreshStepBar();
    });
    connect(m_worker, &StageWorker::failed, this, [this](const QString& s, const QString& msg) {
        // Everything says the stage ended before the dialog opens (it waits for the user).
        m_cancel->setEnabled(false);
        m_progress->reset();
        m_progressLabel->setText(tr("%1 failed").arg(s));
        m_launcher->setRecomputing(false);
        refreshStepBar();
        reportFailure(s, msg);
    });
    connect(m_worker, &StageWorker::cancelled, this, [this](const QString& s) {
        log(tr("%1: cancelled (project unchanged)").arg(s));
        m_cancel->setEnabled(false);
        m_progress->reset();
        m_progressLabel->setText(tr("%1 cancelled").arg(s));
        m_launcher->setRecomputing(false);
        refreshStepBar();
    });
}

void MainWindow::playTick() {
    const Character* c = m_doc->source() ? &m_doc->source()->character : nullptr;
    if (!c || m_clipIndex < 0 || m_clipIndex >= static_cast<int>(c->animations.size())) return;
    const double d = std::max(1e-3, c->animations[m_clipIndex].duration);
    // Real time, not ticks: a slow frame (software GL) must not slow the clip down.
    const double dt = std::min(0.25, m_playClock.restart() / 1000.0) * m_previewPage->speed();
    m_played += dt;
    // Inside the loop range (the whole clip unless one is set).
    const double in = m_timeline->loopIn(), out = m_timeline->duration() > 0 ? m_timeline->loopOut() : d;
    const double t = m_time + dt;
    setPlaybackTime(t >= in && t < out ? t : in + std::fmod(std::max(0.0, t - in), std::max(1e-3, out - in)));
}

MainWindow::~MainWindow() {
    m_worker->cancel();
    m_worker->waitForDone();
}

void MainWindow::resetLayout() {
    restoreState(m_defaultState);
    QList<QDockWidget*> left, right;
    for (auto* d : findChildren<QDockWidget*>()) {
        d->show();
        if (dockWidgetArea(d) == Qt::LeftDockWidgetArea) left << d;
        if (dockWidgetArea(d) == Qt::RightDockWidgetArea) right << d;
    }
    resizeDocks(left, QList<int>(left.size(), 300), Qt::Horizontal);
    resizeDocks(right, QList<int>(right.size(), 430), Qt::Horizontal);
    if (auto* log = findChild<QDockWidget*>("logDock")) resizeDocks({log}, {150}, Qt::Vertical);
}

bool MainWindow::hasCandidatesStage() const { return candidatesBuiltIn(); }
bool MainWindow::hasCorrespondenceStage() const { return correspondenceBuiltIn(); }
bool MainWindow::hasTransferStage() const { return transferBuiltIn(); }

// ---- refresh -----------------------------------------------------------------------------------

void MainWindow::refreshViews() {
    const LoadedCharacter* s = m_doc->source();
    const LoadedCharacter* t = m_doc->target();
    if (s) m_sourceView->setSurface(surfaceOf(*s)); else m_sourceView->clear();
    if (t) m_targetView->setSurface(surfaceOf(*t)); else m_targetView->clear();
    m_sourceLabel->setText(s ? tr("Source — %1").arg(QFileInfo(QString::fromStdString(s->path)).fileName()) : tr("Source (drop a rigged character here)"));
    m_targetLabel->setText(t ? tr("Target — %1").arg(QFileInfo(QString::fromStdString(t->path)).fileName()) : tr("Target (drop a static mesh here)"));
    m_sourcePanel->setCharacter(s);
    m_targetPanel->setCharacter(t);
    m_loadPage->refresh();
    m_previewPage->showInputs();
    m_clipIndex = -1;
    m_heatJointIndex = -1;
    m_time = 0;
    m_timeline->setClip(0, 30, {});
    setPlaying(false);
    refreshCandidates();
    refreshMarkers();
    refreshSkeletons();
    refreshHeat();
    refreshJointColors();
    refreshPropJoints();
    refreshStepBar();
    m_sourceView->update();
    m_targetView->update();
}

void MainWindow::refreshCandidates() {
    const Project& p = m_doc->project();
    static const CandidateResult none;
    const CandidateResult& source = p.sourceCandidates ? *p.sourceCandidates : none;
    const CandidateResult& target = p.targetCandidates ? *p.targetCandidates : none;
    m_sourceView->setCandidates(source.heads);
    m_targetView->setCandidates(target.heads);
    m_sourceView->setClusters(source.clusterOf);
    m_targetView->setClusters(target.clusterOf);
    if (m_candidatesPage->clusterColors()->isChecked())
        for (auto* v : {m_sourceView, m_targetView}) v->setColorMode(VtkViewport::ColorMode::Clusters);
    refreshStepBar();
}

void MainWindow::refreshMarkers() {
    std::vector<ViewportMarker> src, tgt;
    const auto& pairs = m_doc->project().markers.pairs;
    for (int i = 0; i < static_cast<int>(pairs.size()); ++i) {
        const bool sel = i == m_doc->selectedPair();
        const QColor c = markerColor(markerKey(m_doc->state(), i));
        src.push_back({pairs[i].source, i + 1, c, sel});
        tgt.push_back({pairs[i].target, i + 1, c, sel});
    }
    const int next = static_cast<int>(pairs.size()) + 1;
    if (m_pendingSource >= 0) src.push_back({m_pendingSource, next, QColor(255, 255, 255), true});
    if (m_pendingTarget >= 0) tgt.push_back({m_pendingTarget, next, QColor(255, 255, 255), true});
    m_sourceView->setMarkers(src);
    m_targetView->setMarkers(tgt);
    m_markersPage->setPending(m_pendingSource, m_pendingTarget);
    m_markersPage->refresh();
    refreshStepBar();
}

QString MainWindow::nextBlockedReason() const {
    const Document& d = *m_doc;
    if (m_worker->isRunning()) return tr("Wait for “%1” to finish (or cancel it).").arg(m_worker->currentStage());
    switch (m_step) {
        case 0:
            if (!d.source()) return tr("Load a rigged source character.");
            if (d.source()->character.skeleton.isEmpty()) return tr("The source has no skeleton: it must be rigged.");
            if (!d.target()) return tr("Load a target mesh.");
            return {};
        case 1:
            if (!hasCandidatesStage()) return {};  // pairs can still be picked on any vertex (Ctrl+click)
            if (!d.hasResult(Stage::Candidates)) return tr("Compute the marker candidates first.");
            if (d.isStale(Stage::Candidates)) return tr("Settings changed: recompute the candidates.");
            return {};
        case 2: {
            if (d.project().markers.size() < 3) return tr("Pair at least 3 markers (%1 so far).").arg(d.project().markers.size());
            return {};
        }
        case 3:
            if (!d.hasResult(Stage::Correspondence)) return tr("Compute the correspondence first.");
            if (d.isStale(Stage::Correspondence)) return tr("Markers or settings changed: recompute the correspondence.");
            return {};
        case 4:
            if (!hasTransferStage()) return tr("The transfer stage is not part of this build yet.");
            if (!d.hasResult(Stage::Transfer)) return tr("Run the transfer first.");
            if (d.isStale(Stage::Transfer)) return tr("An earlier result changed: run the transfer again.");
            return {};
        case 5: return {};
        default:
            if (!d.hasResult(Stage::Transfer)) return tr("No rig to export: run the transfer (step 5).");
            return {};
    }
}

void MainWindow::refreshStepBar() {
    for (int i = 0; i < kStepCount; ++i) {
        auto* b = m_stepButtons[i];
        b->setChecked(i == m_step);
        const Stage st = i == 1 ? Stage::Candidates : i == 3 ? Stage::Correspondence : i == 4 ? Stage::Transfer : Stage::Count;
        QString mark;
        if (st != Stage::Count && m_doc->hasResult(st)) mark = m_doc->isStale(st) ? " ⚠" : " ✓";
        b->setText(QString("%1 %2%3").arg(i + 1).arg(stepTitle(i)).arg(mark));
        b->setToolTip(m_doc->isStale(st) ? tr("Result is stale: an earlier input changed") : tr("Go to step %1 (Alt+%1)").arg(i + 1));
    }
    refreshStatus();
    const QString why = nextBlockedReason();
    m_next->setEnabled(why.isEmpty() && m_step + 1 < kStepCount);
    m_reason->setText(why);
    m_back->setEnabled(m_step > 0);
    for (StepPage* page : m_stepPages) page->refresh();
}

void MainWindow::refreshTitle() {
    const QString name = m_doc->filePath().isEmpty() ? tr("Untitled") : QFileInfo(m_doc->filePath()).fileName();
    setWindowTitle(QString("%1%2 — RigTransfer").arg(name).arg(m_doc->isDirty() ? " *" : ""));
}

void MainWindow::goToStep(int step) {
    step = std::clamp(step, 0, kStepCount - 1);
    m_step = step;
    m_pages->setCurrentIndex(step);
    // Only the shown page counts for the page area's size (a stack sizes itself to its largest page).
    for (int i = 0; i < m_pages->count(); ++i)
        m_pages->widget(i)->setSizePolicy(i == step ? QSizePolicy::Preferred : QSizePolicy::Ignored,
                                          i == step ? QSizePolicy::Preferred : QSizePolicy::Ignored);
    m_pages->adjustSize();
    if (step != 5) setPlaying(false);  // clips play in the preview only
    if (step != 5 && m_weightTools->isPainting()) m_weightTools->setPainting(false);
    refreshJointEditor();
    refreshStepBar();
    refreshHeat();  // the residual heat map belongs to step 4
    applyPose();  // the source stands posed on step 4 only, a clip's pose shows in the preview only
}

void MainWindow::log(const QString& msg) {
    m_log->appendPlainText(QTime::currentTime().toString("HH:mm:ss.zzz ") + msg);
    statusBar()->showMessage(msg.trimmed(), 15000);
}

void MainWindow::reportFailure(const QString& stage, const QString& msg) {
    m_lastError = msg;
    log(tr("%1: FAILED: %2").arg(stage, msg));
    if (!m_quiet) QMessageBox::critical(this, tr("%1 failed").arg(stage), msg + tr("\n\nThe project was left as it was."));
}

int MainWindow::jointBeingPlaced() const { return m_transferPage->jointBeingPlaced(); }

void MainWindow::refreshJointEditor() {
    m_transferPage->refreshJointEditor();
    m_targetView->setHighlightedJoint(m_step == 4 ? jointBeingPlaced() : -1);  // the joint being placed, on step 5
}

// ---- picking -----------------------------------------------------------------------------------

void MainWindow::onPicked(int side, int vertex, Qt::KeyboardModifiers modifiers) {
    if (!m_doc->source() || !m_doc->target()) return;
    const bool anyVertex = modifiers & Qt::ControlModifier;
    const auto& pairs = m_doc->project().markers.pairs;
    // Alt+click, or any click in move mode (M; window managers take Alt+drag for moving windows).
    if (((modifiers & Qt::AltModifier) || m_moveMode->isChecked()) && m_doc->selectedPair() >= 0) {
        commands::moveMarker(*m_doc, m_doc->selectedPair(), side, vertex);
        return;
    }
    // Clicking an existing marker selects its pair.
    for (int i = 0; i < static_cast<int>(pairs.size()); ++i)
        if ((side == 0 ? pairs[i].source : pairs[i].target) == vertex && (side == 0 ? m_pendingTarget : m_pendingSource) < 0) {
            m_doc->selectPair(i);
            return;
        }
    (side == 0 ? m_pendingSource : m_pendingTarget) = vertex;
    log(tr("picked %1 vertex %2%3").arg(side == 0 ? "source" : "target").arg(vertex).arg(anyVertex ? " (any vertex)" : ""));
    if (m_pendingSource >= 0 && m_pendingTarget >= 0) {
        MarkerPair p;
        p.source = m_pendingSource;
        p.target = m_pendingTarget;
        m_pendingSource = m_pendingTarget = -1;
        addPickedPair(p);
    } else {
        refreshMarkers();
    }
}

void MainWindow::jumpToPair(int row) {
    const MarkerSet& markers = m_doc->project().markers;
    if (row < 0 || row >= markers.size()) return;
    m_doc->selectPair(row);
    const MarkerPair& p = markers.pairs[row];
    if (m_sourceView->hasSurface() && p.source >= 0) m_sourceView->centerOn(m_sourceView->weldedPosition(p.source));
    if (m_targetView->hasSurface() && p.target >= 0) m_targetView->centerOn(m_targetView->weldedPosition(p.target));
}

QString MainWindow::shortcutsText() const { return rt::ui::shortcutsText(findChildren<QAction*>()); }

void MainWindow::logKeptMarkers(const commands::KeptMarkers& kept, int side) {
    const QString input = side == 0 ? tr("source") : side == 1 ? tr("target") : tr("inputs");
    if (kept.dropped == 0)
        log(tr("kept all %1 marker pairs (their positions lie on the new %2)").arg(kept.kept).arg(input));
    else if (kept.kept == 0)
        log(tr("dropped %1 marker pairs: their positions are off the new %2 (Undo brings them back)").arg(kept.dropped).arg(input));
    else
        log(tr("kept %1 marker pairs, dropped %2 marker pairs whose positions are off the new %3 (Undo brings them back)")
                .arg(kept.kept).arg(kept.dropped).arg(input));
}

}  // namespace rt::ui
