#include "ui/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QStandardItemModel>
#include <QScrollArea>
#include <QStackedWidget>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTableView>
#include <QTimer>
#include <QToolButton>
#include <QUndoView>
#include <QVBoxLayout>
#include <filesystem>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/input_checks.h"
#include "core/rig/closest_point.h"
#include "core/rig/skinning.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/help_text.h"
#include "ui/models/marker_colors.h"
#include "ui/models/marker_table_model.h"
#include "ui/panels/character_panel.h"
#include "ui/skinned_positions.h"
#include "ui/steps/export_page.h"
#include "ui/steps/timeline.h"
#include "ui/steps/weight_tools.h"
#include "ui/weight_edits.h"
#include "ui/symmetric_markers.h"
#include "ui/viewports/vtk_viewport.h"
#include "ui/workers/stage_worker.h"
#ifdef RT_HAVE_CANDIDATES
#include "core/markers/candidates.h"
#endif
#ifdef RT_HAVE_CORRESPONDENCE
#include "core/correspondence/correspondence.h"
#endif
#ifdef RT_HAVE_TRANSFER
#include "core/pipeline/transfer_pipeline.h"
#endif

namespace rt::ui {

namespace {

const char* kStepTitles[MainWindow::kStepCount] = {"Load", "Candidates", "Pair markers", "Correspondence",
                                                  "Skeleton && skin", "Preview", "Export"};

Eigen::MatrixX3d concatenated(const std::vector<Eigen::MatrixX3d>& parts) {
    Eigen::Index n = 0;
    for (const auto& p : parts) n += p.rows();
    Eigen::MatrixX3d V(n, 3);
    Eigen::Index o = 0;
    for (const auto& p : parts) {
        V.middleRows(o, p.rows()) = p;
        o += p.rows();
    }
    return V;
}

ViewportSurface surfaceOf(const LoadedCharacter& lc) {
    const Character& c = lc.character;
    ViewportSurface s;
    std::vector<Eigen::MatrixX3d> parts;
    Eigen::Index nf = 0;
    bool allUV = true;
    for (const auto& m : c.meshes) {
        parts.push_back(m.V);
        nf += m.F.rows();
        allUV = allUV && m.UV.rows() == m.V.rows();
    }
    s.V = concatenated(parts);
    s.F.resize(nf, 3);
    if (allUV) s.UV.resize(s.V.rows(), 2);
    Eigen::Index vo = 0, fo = 0;
    for (const auto& m : c.meshes) {
        s.F.middleRows(fo, m.F.rows()) = m.F.array() + static_cast<int>(vo);
        if (allUV) s.UV.middleRows(vo, m.V.rows()) = m.UV;
        vo += m.V.rows();
        fo += m.F.rows();
    }
    for (const auto& m : c.meshes) {
        if (m.material < 0 || m.material >= static_cast<int>(c.materials.size())) continue;
        const std::string& tex = c.materials[m.material].baseColorTexture;
        if (tex.empty()) continue;
        const QDir dir = QFileInfo(QString::fromStdString(lc.path)).absoluteDir();
        s.texturePath = dir.absoluteFilePath(QString::fromStdString(tex));
        break;
    }
    s.weldedOf = lc.welded.weldedOf;
    s.weldedV = lc.welded.mesh.V;
    return s;
}

std::shared_ptr<const LoadedCharacter> loadOne(const QString& path, const rt::Progress& progress) {
    progress.update(0.0, "reading " + QFileInfo(path).fileName().toStdString());
    QElapsedTimer t;
    t.start();
    auto lc = std::make_shared<LoadedCharacter>();
    lc->path = QFileInfo(path).absoluteFilePath().toStdString();
    lc->character = loadCharacter(lc->path);
    progress.update(0.7, "welding");
    lc->welded = weldSurface(lc->character);
    checkWeldedSurface(lc->character, lc->welded, lc->path);  // a wild vertex: say which, not fail later
    lc->loadMs = t.nsecsElapsed() / 1e6;
    return lc;
}

#ifdef RT_HAVE_TRANSFER
/// The transfer's parameters from the project's settings (steps 4 and 5). Step 4 poses the source with
/// them (prepareSource), so its correspondence is the one transferRig would compute itself.
TransferParams transferParamsOf(const Project& project, bool fitted) {
    TransferParams params;
    params.correspondence = fitted ? CorrespondenceMethod::Fitted : CorrespondenceMethod::ClosestPoint;
    params.fitting = project.correspondenceParams;
    const TransferSettings& ts = project.transferSettings;
    params.prefit.enabled = ts.poseFit;
    params.skin.maxDistance = ts.maxDistance;
    params.skin.maxNormalAngle = ts.maxNormalAngle;
    params.skin.smoothingIterations = ts.smoothingIterations;
    params.skinStiffnessEnd = ts.skinStiffness;
    params.skeleton.markerPull = ts.markerPull;
    params.jointPlacements = project.jointPlacements;
    return params;
}
#endif

/// "posed the source: arm_L 45.0°, arm_R 45.0°" (largest turn first), or why it was not posed.
QString poseFitSummary(const ArticulatedPrefitResult& fit, const Skeleton& skeleton, bool enabled) {
    if (!enabled) return QObject::tr("pose fit off: the source keeps its own pose");
    std::vector<std::pair<double, int>> turned;
    for (int j = 0; j < static_cast<int>(fit.turnDegrees.size()) && j < skeleton.jointCount(); ++j)
        if (std::abs(fit.turnDegrees[j]) >= 0.05) turned.push_back({std::abs(fit.turnDegrees[j]), j});
    QStringList lengths;
    for (int j = 0; j < static_cast<int>(fit.lengthFactor.size()) && j < skeleton.jointCount(); ++j)
        if (std::abs(fit.lengthFactor[j] - 1.0) >= 5e-4)
            lengths << QString("%1 ×%2").arg(QString::fromStdString(skeleton.joints[j].name)).arg(fit.lengthFactor[j], 0, 'f', 3);
    const QString lengthText = lengths.isEmpty() ? QString() : QObject::tr("; bone lengths: %1").arg(lengths.join(", "));
    if (!fit.posed || turned.empty())
        return lengths.isEmpty() ? QObject::tr("pose fit: the source already stands like the target (no joint turned)")
                                 : QObject::tr("pose fit: no joint turned") + lengthText;
    std::sort(turned.begin(), turned.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    QStringList parts;
    for (const auto& [deg, j] : turned)
        parts << QString("%1 %2°").arg(QString::fromStdString(skeleton.joints[j].name)).arg(deg, 0, 'f', 1);
    return QObject::tr("posed the source: %1").arg(parts.join(", ")) + lengthText;
}

/// The inputs of a stage, for naming the files behind the core's placeholders ("<source>", "<markers>").
struct StageFiles {
    JobFiles files;
    std::string largest;  ///< the larger input, which an out-of-memory message names
    long long vertices = -1;
};

StageFiles stageFiles(const Document& doc) {
    StageFiles s;
    if (doc.source()) s.files.source = doc.source()->path;
    if (doc.target()) s.files.target = doc.target()->path;
    s.files.markers = QObject::tr("the marker pairs (step 3)").toStdString();
    const LoadedCharacter* big = doc.source();
    if (doc.target() && (!big || doc.target()->character.vertexCount() >= big->character.vertexCount())) big = doc.target();
    if (big) s.largest = big->path, s.vertices = big->character.vertexCount();
    return s;
}

/// Runs a stage's work; an InputError names its file, std::bad_alloc becomes "not enough memory for FILE".
std::function<void()> namingInputs(const StageFiles& s, const std::function<std::function<void()>()>& work) {
    try {
        return work();
    } catch (const InputError& e) {
        throw nameInputFile(e, s.files);
    } catch (const std::bad_alloc&) {
        throw Error(outOfMemoryMessage(s.largest, s.vertices));
    }
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setObjectName("MainWindow");
    m_doc = new Document(this);
    m_worker = new StageWorker(this);
    m_markerModel = new MarkerTableModel(m_doc, this);
    m_sourceSkin = std::make_unique<SkinnedPositions>();
    m_targetSkin = std::make_unique<SkinnedPositions>();
    buildUi();
    buildMenus();
    buildPlayMenu();
    buildStatusBar();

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
        const Project& p = m_doc->project();
        const QSignalBlocker b0(m_method);
        const int mi = m_method->findData(QString::fromStdString(p.correspondenceMethod));
        if (mi >= 0) m_method->setCurrentIndex(mi);
        const QSignalBlocker b1(m_k), b2(m_distance), b3(m_seed), b4(m_solver), b5(m_rounds), b6(m_markerWeight),
            b7(m_maxInfluences), b8(m_format), b9(m_exportPath), b10(m_matchDistance), b11(m_matchAngle),
            b12(m_smoothing), b13(m_skinStiffness), b14(m_markerPull), b15(m_poseFit);
        m_k->setValue(p.candidateParams.count);
        m_distance->setCurrentIndex(p.candidateParams.geodesic ? 0 : 1);
        m_seed->setValue(static_cast<int>(p.candidateParams.seed));
        m_solver->setCurrentIndex(static_cast<int>(p.correspondenceParams.solver));
        m_rounds->setValue(p.correspondenceParams.fairingRounds);
        m_markerWeight->setValue(p.correspondenceParams.markerWeight);
        m_matchDistance->setValue(100 * p.transferSettings.maxDistance);
        m_matchAngle->setValue(p.transferSettings.maxNormalAngle);
        m_smoothing->setValue(p.transferSettings.smoothingIterations);
        m_skinStiffness->setValue(p.transferSettings.skinStiffness);
        m_markerPull->setValue(p.transferSettings.markerPull);
        m_poseFit->setChecked(p.transferSettings.poseFit);
        m_maxInfluences->setValue(p.exportSettings.maxInfluences);
        m_format->setCurrentText(QString::fromStdString(p.exportSettings.format));
        m_exportPath->setText(QString::fromStdString(p.exportSettings.path));
    });
    connect(m_doc->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::refreshTitle);
    connect(m_doc, &Document::filePathChanged, this, &MainWindow::refreshTitle);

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
        m_recomputing = false;
        refreshStepBar();
        reportFailure(s, msg);
    });
    connect(m_worker, &StageWorker::cancelled, this, [this](const QString& s) {
        log(tr("%1: cancelled (project unchanged)").arg(s));
        m_cancel->setEnabled(false);
        m_progress->reset();
        m_progressLabel->setText(tr("%1 cancelled").arg(s));
        m_recomputing = false;
        refreshStepBar();
    });

    m_autosave = new QTimer(this);
    m_autosave->setInterval(3 * 60 * 1000);
    connect(m_autosave, &QTimer::timeout, this, &MainWindow::autosave);
    m_autosave->start();
    m_playTimer = new QTimer(this);
    m_playTimer->setInterval(15);  // frames as fast as the views draw them; the clip runs in real time
    connect(m_playTimer, &QTimer::timeout, this, [this] {
        const Character* c = m_doc->source() ? &m_doc->source()->character : nullptr;
        if (!c || m_clipIndex < 0 || m_clipIndex >= static_cast<int>(c->animations.size())) return;
        const double d = std::max(1e-3, c->animations[m_clipIndex].duration);
        // Real time, not ticks: a slow frame (software GL) must not slow the clip down.
        const double dt = std::min(0.25, m_playClock.restart() / 1000.0) * m_speedFactor;
        m_played += dt;
        // Inside the loop range (the whole clip unless one is set).
        const double in = m_timeline->loopIn(), out = m_timeline->duration() > 0 ? m_timeline->loopOut() : d;
        const double t = m_time + dt;
        setPlaybackTime(t >= in && t < out ? t : in + std::fmod(std::max(0.0, t - in), std::max(1e-3, out - in)));
    });

    QSettings settings;
    m_defaultState = saveState();
    resetLayout();
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
    refreshViews();
    refreshTitle();
    goToStep(0);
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

bool MainWindow::hasCandidatesStage() const {
#ifdef RT_HAVE_CANDIDATES
    return true;
#else
    return false;
#endif
}
bool MainWindow::hasCorrespondenceStage() const {
#ifdef RT_HAVE_CORRESPONDENCE
    return true;
#else
    return false;
#endif
}
bool MainWindow::hasTransferStage() const {
#ifdef RT_HAVE_TRANSFER
    return true;
#else
    return false;
#endif
}

// ---- layout ------------------------------------------------------------------------------------

QWidget* MainWindow::buildViewPane(VtkViewport* view, const QString& title, QLabel** label) {
    auto* pane = new QWidget;
    auto* v = new QVBoxLayout(pane);
    v->setContentsMargins(2, 2, 2, 2);
    auto* bar = new QHBoxLayout;
    *label = new QLabel(title);
    (*label)->setStyleSheet("font-weight: bold");
    // On its own row, and a long file name is cut, not a reason for a wider window.
    (*label)->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    v->addWidget(*label);
    bar->addStretch(1);
    auto button = [&](const QString& text, const QString& tip, auto fn) {
        auto* b = new QToolButton;
        b->setText(text);
        b->setToolTip(tip);
        connect(b, &QToolButton::clicked, view, fn);
        bar->addWidget(b);
        return b;
    };
    button(tr("Reset"), tr("Reset view (R)"), [view] { view->resetView(); });
    button(tr("Front"), tr("Front view (F)"), [view] { view->setViewDirection(VtkViewport::ViewDirection::Front); });
    button(tr("Side"), tr("Side view (S)"), [view] { view->setViewDirection(VtkViewport::ViewDirection::Side); });
    button(tr("Top"), tr("Top view (T)"), [view] { view->setViewDirection(VtkViewport::ViewDirection::Top); });
    auto* wire = button(tr("Wire"), tr("Wireframe (W)"), [] {});
    wire->setCheckable(true);
    connect(wire, &QToolButton::toggled, view, [view](bool on) { view->setWireframe(on); });
    auto* mode = new QComboBox;
    mode->addItems({tr("Shaded"), tr("Textured"), tr("Clusters"), tr("Heat map"), tr("Dominant joint"), tr("All influences"),
                    tr("Matched / inpainted")});
    mode->setToolTip(tr("Colouring"));
    mode->setObjectName(QString(view->objectName()).replace("View", "Coloring"));
    connect(mode, &QComboBox::currentIndexChanged, view, [view](int i) { view->setColorMode(static_cast<VtkViewport::ColorMode>(i)); });
    // The menu says what the surface shows (a heat map set by a step, Shaded when there is nothing to colour).
    connect(view, &VtkViewport::colorModeShown, mode, [mode](VtkViewport::ColorMode m) {
        const QSignalBlocker block(mode);
        mode->setCurrentIndex(static_cast<int>(m));
    });
    // Only what the view has to show is offered ("Textured" only for a file with a texture).
    static const char* missing[VtkViewport::kColorModeCount] = {
        "", QT_TR_NOOP("This file has no texture"), QT_TR_NOOP("Compute the candidates first (step 2)"),
        QT_TR_NOOP("Choose a joint (weights) or tick the residual heat map (step 4)"), QT_TR_NOOP("No skin weights here yet"),
        QT_TR_NOOP("No skin weights here yet"), QT_TR_NOOP("After the transfer (step 5), on the target")};
    auto offer = [mode, view] {
        auto* items = qobject_cast<QStandardItemModel*>(mode->model());
        for (int i = 0; items && i < VtkViewport::kColorModeCount; ++i) {
            const bool can = view->canShow(static_cast<VtkViewport::ColorMode>(i));
            items->item(i)->setEnabled(can || i == 0);
            items->item(i)->setToolTip(can ? QString() : tr(missing[i]));
        }
    };
    connect(view, &VtkViewport::colorModesChanged, mode, offer);
    offer();
    bar->addWidget(mode);
    v->addLayout(bar);
    v->addWidget(view, 1);
    return pane;
}

void MainWindow::buildUi() {
    auto* central = new QWidget;
    auto* col = new QVBoxLayout(central);
    col->setContentsMargins(4, 4, 4, 4);

    auto* stepBar = new QHBoxLayout;
    for (int i = 0; i < kStepCount; ++i) {
        auto* b = new QToolButton;
        b->setText(QString("%1 %2").arg(i + 1).arg(tr(kStepTitles[i])));
        b->setCheckable(true);
        b->setAutoRaise(true);
        b->setToolTip(tr("Go to step %1 (Alt+%1)").arg(i + 1));
        connect(b, &QToolButton::clicked, this, [this, i] { goToStep(i); });
        m_stepButtons << b;
        stepBar->addWidget(b);
        if (i + 1 < kStepCount) stepBar->addWidget(new QLabel("›"));
    }
    stepBar->addStretch(1);
    col->addLayout(stepBar);

    m_sourceView = new VtkViewport;
    m_sourceView->setObjectName("sourceView");
    m_targetView = new VtkViewport;
    m_targetView->setObjectName("targetView");
    auto* split = new QSplitter(Qt::Horizontal);
    split->addWidget(buildViewPane(m_sourceView, tr("Source"), &m_sourceLabel));
    split->addWidget(buildViewPane(m_targetView, tr("Target"), &m_targetLabel));
    col->addWidget(split, 1);
    connect(m_sourceView, &VtkViewport::vertexPicked, this, [this](int v, Qt::KeyboardModifiers m) { onPicked(0, v, m); });
    connect(m_targetView, &VtkViewport::vertexPicked, this, [this](int v, Qt::KeyboardModifiers m) { onPicked(1, v, m); });
    connect(m_sourceView, &VtkViewport::filesDropped, this, [this](const QStringList& p) {
        if (p.size() >= 2) loadInputs(p[0], p[1]);
        else if (p[0].endsWith(".rtproj")) { if (maybeSave()) openProject(p[0]); }
        else loadInput(0, p[0]);
    });
    connect(m_targetView, &VtkViewport::filesDropped, this, [this](const QStringList& p) {
        if (p[0].endsWith(".rtproj")) { if (maybeSave()) openProject(p[0]); }
        else loadInput(1, p[0]);
    });

    m_pages = new QStackedWidget;
    for (int i = 0; i < kStepCount; ++i) m_pages->addWidget(buildStepPage(i));
    auto* bottom = new QHBoxLayout;
    // The step pages scroll rather than widen the window (it must fit a 1440-pixel screen with its docks).
    auto* pageScroll = new QScrollArea;
    pageScroll->setObjectName("pageScroll");
    pageScroll->setWidget(m_pages);
    pageScroll->setWidgetResizable(true);
    pageScroll->setFrameShape(QFrame::NoFrame);
    bottom->addWidget(pageScroll, 1);
    auto* nav = new QVBoxLayout;
    m_back = new QPushButton(tr("‹ Back"));
    m_back->setShortcut(QKeySequence("Alt+Left"));
    m_next = new QPushButton(tr("Next ›"));
    m_next->setShortcut(QKeySequence("Alt+Right"));
    m_reason = new QLabel;
    m_reason->setObjectName("nextReason");
    m_reason->setWordWrap(true);
    m_reason->setStyleSheet("color: #b05000");
    m_reason->setMaximumWidth(260);
    connect(m_back, &QPushButton::clicked, this, [this] { goToStep(m_step - 1); });
    connect(m_next, &QPushButton::clicked, this, [this] { if (nextBlockedReason().isEmpty()) goToStep(m_step + 1); });
    auto* navRow = new QHBoxLayout;
    navRow->addWidget(m_back);
    navRow->addWidget(m_next);
    nav->addLayout(navRow);
    nav->addWidget(m_reason);
    nav->addStretch(1);
    bottom->addLayout(nav);
    auto* bottomW = new QWidget;
    bottomW->setLayout(bottom);
    bottomW->setMaximumHeight(215);
    col->addWidget(bottomW);
    setCentralWidget(central);

    auto dock = [this](const QString& title, const QString& name, QWidget* w, Qt::DockWidgetArea area) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        d->setWidget(w);
        addDockWidget(area, d);
        return d;
    };
    m_sourcePanel = new CharacterPanel(tr("source"));
    m_targetPanel = new CharacterPanel(tr("target"));
    m_sourcePanel->setObjectName("sourcePanel");
    m_targetPanel->setObjectName("targetPanel");
    m_sourcePanel->setMinimumWidth(230);
    m_targetPanel->setMinimumWidth(230);
    auto* ds = dock(tr("Source"), "sourceDock", m_sourcePanel, Qt::LeftDockWidgetArea);
    auto* dt = dock(tr("Target"), "targetDock", m_targetPanel, Qt::LeftDockWidgetArea);
    tabifyDockWidget(ds, dt);
    ds->raise();
    connect(m_sourcePanel, &CharacterPanel::jointSelected, this, [this](int j) { setHeatJoint(j); });
    // Shift+click on a bone in either view shows that joint's weights (the skeletons share joint order).
    for (VtkViewport* v : {m_sourceView, m_targetView})
        connect(v, &VtkViewport::bonePicked, this, [this](int j) {
            setHeatJoint(j);
            if (m_placeJoint && j >= 0 && j < m_placeJoint->count()) m_placeJoint->setCurrentIndex(j);  // step 5's editor
            if (m_doc->source() && j < m_doc->source()->character.skeleton.jointCount())
                log(tr("weights of joint %1").arg(QString::fromStdString(m_doc->source()->character.skeleton.joints[j].name)));
        });
    connect(m_targetPanel, &CharacterPanel::jointSelected, this, [this](int j) { setHeatJoint(j); });
    // Ctrl+Shift+click inside a limb of the target (step 5): the joint being placed goes to the limb's middle
    // under the cursor (between where the view ray enters and leaves the surface).
    connect(m_sourceView, &VtkViewport::insidePicked, this,
            [this] { log(tr("Ctrl+Shift+click in the target view places step 5's joint")); });
    connect(m_targetView, &VtkViewport::insidePicked, this, [this](const Eigen::Vector3d& x) {
        const auto& rig = m_doc->state().transferred;
        const int j = m_step == 4 ? jointBeingPlaced() : -1;
        if (j < 0) {
            log(tr("Ctrl+Shift+click places a joint on step 5, after a transfer"));
            return;
        }
        if (shownClip() >= 0) {  // the view shows a clip's pose, and the placement is a bind position
            log(tr("Ctrl+Shift+click places joints in the bind pose: choose \"(bind pose)\" in the preview first"));
            return;
        }
        commands::placeJoint(*m_doc, rig->skeleton.joints[j].name, x);
        log(tr("placed joint %1 at (%2, %3, %4)").arg(QString::fromStdString(rig->skeleton.joints[j].name))
                .arg(x.x(), 0, 'f', 3).arg(x.y(), 0, 'f', 3).arg(x.z(), 0, 'f', 3));
    });

    m_markerTable = new QTableView;
    m_markerTable->setModel(m_markerModel);
    m_markerTable->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_markerTable->setSelectionMode(QAbstractItemView::ExtendedSelection);
    m_markerTable->setDragDropMode(QAbstractItemView::InternalMove);
    m_markerTable->setDragEnabled(true);
    m_markerTable->setDropIndicatorShown(true);
    m_markerTable->verticalHeader()->hide();
    // Numbers and the status at their full width; the name takes the rest (elided when the panel is narrow).
    m_markerTable->horizontalHeader()->setStretchLastSection(false);
    m_markerTable->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_markerTable->horizontalHeader()->setSectionResizeMode(MarkerTableModel::Name, QHeaderView::Stretch);
    m_markerTable->horizontalHeader()->setMinimumSectionSize(40);
    connect(m_markerTable->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
            [this](const QModelIndex& cur) { m_doc->selectPair(cur.isValid() ? cur.row() : -1); });
    connect(m_markerTable, &QTableView::doubleClicked, this, [this](const QModelIndex& i) {
        // Jump to: centre both views on the pair (the vertex columns are edited on double-click instead).
        if (!i.isValid() || i.column() == MarkerTableModel::SourceVertex || i.column() == MarkerTableModel::TargetVertex) return;
        jumpToPair(i.row());
    });
    auto* markerBox = new QWidget;
    markerBox->setMinimumWidth(380);
    auto* mv = new QVBoxLayout(markerBox);
    mv->setContentsMargins(0, 0, 0, 0);
    mv->addWidget(m_markerTable);
    auto* mb = new QHBoxLayout;
    auto* del = new QPushButton(tr("Delete"));
    auto* up = new QPushButton(tr("Up"));
    auto* down = new QPushButton(tr("Down"));
    mb->addWidget(del);
    mb->addWidget(up);
    mb->addWidget(down);
    mb->addStretch(1);
    mv->addLayout(mb);
    connect(del, &QPushButton::clicked, this, [this] {
        std::vector<int> rows;
        for (const auto& i : m_markerTable->selectionModel()->selectedRows()) rows.push_back(i.row());
        commands::removeMarkerPairs(*m_doc, rows);
    });
    connect(up, &QPushButton::clicked, this, [this] {
        const int r = m_doc->selectedPair();
        if (r > 0) { commands::reorderMarkerPair(*m_doc, r, r - 1); m_doc->selectPair(r - 1); }
    });
    connect(down, &QPushButton::clicked, this, [this] {
        const int r = m_doc->selectedPair();
        if (r >= 0 && r + 1 < m_doc->project().markers.size()) { commands::reorderMarkerPair(*m_doc, r, r + 1); m_doc->selectPair(r + 1); }
    });
    dock(tr("Markers"), "markerDock", markerBox, Qt::RightDockWidgetArea);

    auto* logBox = new QWidget;
    auto* lv = new QVBoxLayout(logBox);
    lv->setContentsMargins(0, 0, 0, 0);
    auto* pr = new QHBoxLayout;
    m_progressLabel = new QLabel(tr("idle"));
    m_progressLabel->setObjectName("progressLabel");
    m_progress = new QProgressBar;
    m_progress->setObjectName("progress");
    m_progress->setRange(0, 1000);
    m_cancel = new QPushButton(tr("Cancel"));
    m_cancel->setEnabled(false);
    m_cancel->setShortcut(QKeySequence("Esc"));
    connect(m_cancel, &QPushButton::clicked, m_worker, &StageWorker::cancel);
    pr->addWidget(m_progressLabel);
    pr->addWidget(m_progress, 1);
    pr->addWidget(m_cancel);
    lv->addLayout(pr);
    m_log = new QPlainTextEdit;
    m_log->setReadOnly(true);
    m_log->setMaximumBlockCount(5000);
    lv->addWidget(m_log);
    dock(tr("Log"), "logDock", logBox, Qt::BottomDockWidgetArea);

    auto* undoView = new QUndoView(m_doc->undoStack());
    undoView->setEmptyLabel(tr("<project opened>"));
    dock(tr("History"), "historyDock", undoView, Qt::RightDockWidgetArea);
    resize(1500, 950);
}

QWidget* MainWindow::buildStepPage(int step) {
    auto* page = new QWidget;
    auto* form = new QFormLayout(page);
    auto* title = new QLabel(QString("<b>%1. %2</b>").arg(step + 1).arg(tr(kStepTitles[step]).replace("&&", "&amp;")));
    form->addRow(title);
    m_stageNote[step] = new QLabel;
    m_stageNote[step]->setWordWrap(true);
    switch (step) {
        case 0: {
            auto* row = new QHBoxLayout;
            auto* s = new QPushButton(tr("Load source…"));
            auto* t = new QPushButton(tr("Load target…"));
            connect(s, &QPushButton::clicked, this, [this] {
                const QString p = QFileDialog::getOpenFileName(this, tr("Rigged source character"), {}, tr("Characters (*.gltf *.glb *.dae *.fbx *.obj);;All files (*)"));
                if (!p.isEmpty()) loadInput(0, p);
            });
            connect(t, &QPushButton::clicked, this, [this] {
                const QString p = QFileDialog::getOpenFileName(this, tr("Static target mesh"), {}, tr("Meshes (*.obj *.gltf *.glb *.dae *.fbx);;All files (*)"));
                if (!p.isEmpty()) loadInput(1, p);
            });
            row->addWidget(s);
            row->addWidget(t);
            row->addStretch(1);
            form->addRow(row);
            m_loadSummary = new QLabel(tr("Drop a rigged character on the left view and a static mesh on the right one."));
            form->addRow(m_loadSummary);
            break;
        }
        case 1: {
            m_k = new QSpinBox;
            m_k->setRange(3, 500);
            m_k->setValue(CandidateParams{}.count);
            m_distance = new QComboBox;
            m_distance->addItems({tr("geodesic"), tr("Euclidean")});
            m_seed = new QSpinBox;
            m_seed->setRange(0, 1 << 30);
            m_seed->setValue(1);
            auto push = [this] {
                CandidateParams p;
                p.count = m_k->value();
                p.geodesic = m_distance->currentIndex() == 0;
                p.seed = static_cast<unsigned>(m_seed->value());
                commands::setCandidateParams(*m_doc, p);
            };
            connect(m_k, &QSpinBox::valueChanged, this, push);
            connect(m_distance, &QComboBox::currentIndexChanged, this, push);
            connect(m_seed, &QSpinBox::valueChanged, this, push);
            auto* row = new QHBoxLayout;
            row->addWidget(new QLabel(tr("k (target; source gets 2k)")));
            row->addWidget(m_k);
            row->addWidget(new QLabel(tr("distance")));
            row->addWidget(m_distance);
            row->addWidget(new QLabel(tr("seed")));
            row->addWidget(m_seed);
            row->addStretch(1);
            form->addRow(row);
            row = new QHBoxLayout;
            m_runCandidates = new QPushButton(tr("Compute candidates (Ctrl+Return)"));
            connect(m_runCandidates, &QPushButton::clicked, this, &MainWindow::runCandidates);
            row->addWidget(m_runCandidates);
            m_clusterColors = new QCheckBox(tr("colour clusters"));
            connect(m_clusterColors, &QCheckBox::toggled, this, [this](bool on) {
                for (auto* v : {m_sourceView, m_targetView}) v->setColorMode(on ? VtkViewport::ColorMode::Clusters : VtkViewport::ColorMode::Shaded);
            });
            row->addWidget(m_clusterColors);
            row->addStretch(1);
            form->addRow(row);
            break;
        }
        case 2: {
            m_pairSummary = new QLabel;
            m_pairSummary->setWordWrap(true);
            auto* help = new QLabel(tr("Click a candidate in the source view, then the matching one in the target view (either order). "
                                       "Ctrl+click picks any vertex. To move the selected pair's marker, press M (move mode) and click, "
                                       "or Alt+click. Delete removes the selected pairs."));
            help->setObjectName("pairHelp");
            help->setWordWrap(true);
            form->addRow(help);
            form->addRow(m_pairSummary);
            break;
        }
        case 3: {
            m_method = new QComboBox;
            m_method->addItem(tr("closest point after marker alignment (baseline)"), "closest");
            if (hasCorrespondenceStage()) m_method->insertItem(0, tr("fitted (fair, fit, read back)"), "fitted");
            m_solver = new QComboBox;
            m_solver->addItems({"cholesky", "lbfgs", "cg", "lm"});
            m_rounds = new QSpinBox;
            m_rounds->setRange(1, 1000);
            m_rounds->setValue(CorrespondenceParams{}.fairingRounds);
            m_markerWeight = new QDoubleSpinBox;
            m_markerWeight->setRange(1, 1e7);
            m_markerWeight->setDecimals(0);
            m_markerWeight->setValue(CorrespondenceParams{}.markerWeight);
            auto push = [this] {
                CorrespondenceParams p;
                p.solver = static_cast<Solver>(m_solver->currentIndex());
                p.fairingRounds = m_rounds->value();
                p.markerWeight = m_markerWeight->value();
                commands::setCorrespondenceParams(*m_doc, p, m_method->currentData().toString().toStdString());
            };
            connect(m_method, &QComboBox::currentIndexChanged, this, push);
            connect(m_solver, &QComboBox::currentIndexChanged, this, push);
            connect(m_rounds, &QSpinBox::valueChanged, this, push);
            connect(m_markerWeight, &QDoubleSpinBox::valueChanged, this, push);
            auto* row = new QHBoxLayout;
            row->addWidget(new QLabel(tr("method")));
            row->addWidget(m_method);
            row->addStretch(1);
            form->addRow(row);
            row = new QHBoxLayout;
            row->addWidget(new QLabel(tr("solver")));
            row->addWidget(m_solver);
            row->addWidget(new QLabel(tr("rounds")));
            row->addWidget(m_rounds);
            row->addWidget(new QLabel(tr("marker weight")));
            row->addWidget(m_markerWeight);
            row->addStretch(1);
            form->addRow(row);
            row = new QHBoxLayout;
            m_runCorr = new QPushButton(tr("Compute correspondence (Ctrl+Return)"));
            connect(m_runCorr, &QPushButton::clicked, this, &MainWindow::runCorrespondence);
            row->addWidget(m_runCorr);
            m_residualHeat = new QCheckBox(tr("residual heat map"));
            m_residualHeat->setObjectName("residualHeat");
            connect(m_residualHeat, &QCheckBox::toggled, this, &MainWindow::setResidualHeat);
            row->addWidget(m_residualHeat);
            row->addStretch(1);
            form->addRow(row);
            break;
        }
        case 4: {
            const TransferSettings defaults;
            m_matchDistance = new QDoubleSpinBox;
            m_matchDistance->setObjectName("matchDistance");
            m_matchDistance->setRange(0.1, 20);
            m_matchDistance->setDecimals(2);
            m_matchDistance->setSuffix(tr(" %"));
            m_matchDistance->setValue(100 * defaults.maxDistance);
            m_matchDistance->setToolTip(tr("A match is trusted within this share of the target's bounding-box diagonal; "
                                           "the weights of the others are inpainted"));
            m_matchAngle = new QDoubleSpinBox;
            m_matchAngle->setObjectName("matchAngle");
            m_matchAngle->setRange(1, 180);
            m_matchAngle->setDecimals(0);
            m_matchAngle->setSuffix(tr("°"));
            m_matchAngle->setValue(defaults.maxNormalAngle);
            m_matchAngle->setToolTip(tr("... and where the normals agree within this angle"));
            m_smoothing = new QSpinBox;
            m_smoothing->setObjectName("smoothing");
            m_smoothing->setRange(0, 100);
            m_smoothing->setValue(defaults.smoothingIterations);
            m_smoothing->setToolTip(tr("Averaging passes over the inpainted weights"));
            m_skinStiffness = new QDoubleSpinBox;
            m_skinStiffness->setObjectName("skinStiffness");
            m_skinStiffness->setRange(0, 0.01);
            m_skinStiffness->setDecimals(5);
            m_skinStiffness->setSingleStep(0.0001);
            m_skinStiffness->setSpecialValueText(tr("one fit"));
            m_skinStiffness->setValue(defaults.skinStiffness);
            m_skinStiffness->setToolTip(tr("The weights are read off a second fit that ends at this stiffness "
                                           "(lower follows the surface more closely); \"one fit\" uses the skeleton's"));
            m_markerPull = new QDoubleSpinBox;
            m_markerPull->setObjectName("markerPull");
            m_markerPull->setRange(0, 1);
            m_markerPull->setDecimals(2);
            m_markerPull->setSingleStep(0.1);
            m_markerPull->setSpecialValueText(tr("off"));
            m_markerPull->setValue(defaults.markerPull);
            m_markerPull->setToolTip(tr("Where the surface around a joint is untrusted (a knee under a robe), the markers "
                                        "near it slide it along its bone, by this share; \"off\" keeps the surface's placement"));
            m_poseFit = new QCheckBox(tr("pose fit"));
            m_poseFit->setObjectName("poseFit");
            m_poseFit->setChecked(defaults.poseFit);
            m_poseFit->setToolTip(
                tr("First pose the source by its own skeleton onto the target (an arm raised, a leg apart), "
                   "so that everything after compares the target with the source standing like it; "
                   "changing it makes step 4's correspondence stale"));
            auto push = [this] {
                TransferSettings t;
                t.poseFit = m_poseFit->isChecked();
                t.maxDistance = m_matchDistance->value() / 100.0;
                t.maxNormalAngle = m_matchAngle->value();
                t.smoothingIterations = m_smoothing->value();
                t.skinStiffness = m_skinStiffness->value();
                t.markerPull = m_markerPull->value();
                commands::setTransferSettings(*m_doc, t);
            };
            connect(m_matchDistance, &QDoubleSpinBox::valueChanged, this, push);
            connect(m_matchAngle, &QDoubleSpinBox::valueChanged, this, push);
            connect(m_smoothing, &QSpinBox::valueChanged, this, push);
            connect(m_skinStiffness, &QDoubleSpinBox::valueChanged, this, push);
            connect(m_markerPull, &QDoubleSpinBox::valueChanged, this, push);
            connect(m_poseFit, &QCheckBox::toggled, this, push);
            // A grid of two settings a row: the page is narrow between the docks, and nothing may be cut.
            auto* grid = new QGridLayout;
            auto* match = new QHBoxLayout;
            match->addWidget(m_matchDistance);
            match->addWidget(m_matchAngle);
            grid->addWidget(new QLabel(tr("trusted match within")), 0, 0);
            grid->addLayout(match, 0, 1);
            grid->addWidget(new QLabel(tr("smoothing")), 0, 2);
            grid->addWidget(m_smoothing, 0, 3);
            grid->addWidget(new QLabel(tr("skin fit stiffness")), 1, 0);
            grid->addWidget(m_skinStiffness, 1, 1);
            grid->addWidget(new QLabel(tr("marker pull")), 1, 2);
            grid->addWidget(m_markerPull, 1, 3);
            grid->addWidget(m_poseFit, 2, 0);
            grid->setColumnStretch(4, 1);
            form->addRow(grid);
            // Placing a joint by hand (after the transfer): the rig changes at once, the clips follow, and the
            // placement is kept for the next transfers.
            m_placeJoint = new QComboBox;
            m_placeJoint->setObjectName("placeJoint");
            m_placeJoint->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
            m_placeJoint->setMinimumContentsLength(12);
            m_placeJoint->setToolTip(tr("A joint of the transferred skeleton to place by hand"));
            connect(m_placeJoint, &QComboBox::currentIndexChanged, this, [this] { refreshJointEditor(); });
            auto* jointRow = new QHBoxLayout;
            auto* jointNameRow = new QHBoxLayout;
            jointNameRow->addWidget(new QLabel(tr("place joint")));
            jointNameRow->addWidget(m_placeJoint);
            jointNameRow->addStretch(1);
            const char* axes[3] = {"x", "y", "z"};
            for (int k = 0; k < 3; ++k) {
                m_jointPos[k] = new QDoubleSpinBox;
                m_jointPos[k]->setObjectName(QString("jointPos") + axes[k]);
                m_jointPos[k]->setRange(-1e4, 1e4);
                m_jointPos[k]->setDecimals(3);
                m_jointPos[k]->setSingleStep(0.01);
                m_jointPos[k]->setPrefix(QString(axes[k]) + " ");
                connect(m_jointPos[k], &QDoubleSpinBox::valueChanged, this, [this, k](double v) {
                    // Only the edited axis changes (the others keep their unrounded values).
                    const auto& rig = m_doc->state().transferred;
                    const int j = jointBeingPlaced();
                    if (j < 0) return;
                    Eigen::Vector3d position = rig->skeleton.joints[j].globalBind.block<3, 1>(0, 3);
                    position[k] = v;
                    commands::placeJoint(*m_doc, rig->skeleton.joints[j].name, position);
                });
                jointRow->addWidget(m_jointPos[k]);
            }
            jointRow->addStretch(1);
            m_runTransfer = new QPushButton(tr("Transfer skeleton and skin (Ctrl+Return)"));
            connect(m_runTransfer, &QPushButton::clicked, this, &MainWindow::runTransfer);
            m_transferSummary = new QLabel;
            m_transferSummary->setWordWrap(true);
            auto* runRow = new QHBoxLayout;
            runRow->addWidget(m_runTransfer);
            runRow->addWidget(m_transferSummary, 1);
            form->addRow(runRow);
            form->addRow(jointNameRow);
            form->addRow(jointRow);
            refreshJointEditor();
            break;
        }
        case 5:
            buildPreviewPage(form);
            break;
        case 6: {
            m_exportPage = new ExportPage;
            m_format = m_exportPage->format();
            m_maxInfluences = m_exportPage->maxInfluences();
            m_exportPath = m_exportPage->path();
            m_exportButton = m_exportPage->exportButton();
            connect(m_exportPage, &ExportPage::settingsEdited, this, [this] {
                ExportSettings e;
                e.format = m_format->currentText().toStdString();
                e.maxInfluences = m_maxInfluences->value();
                e.path = m_exportPath->text().toStdString();
                commands::setExportSettings(*m_doc, e);
            });
            connect(m_exportPage, &ExportPage::browseRequested, this, [this] {
                const QString p = resolvedExportPath({});
                if (!p.isEmpty()) m_exportPath->setText(p), emit m_exportPage->settingsEdited();
            });
            connect(m_exportPage, &ExportPage::exportRequested, this, [this] { exportResult(m_exportPath->text()); });
            connect(m_exportPage, &ExportPage::transferRequested, this, [this] {
                goToStep(4);
                runTransfer();
            });
            form->addRow(m_exportPage);
            break;
        }
    }
    form->addRow(m_stageNote[step]);
    return page;
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&New project"), QKeySequence::New, this, [this] {
        if (!maybeSave()) return;
        m_doc->reset(DocState{}, {});
    });
    file->addAction(tr("&Open project…"), QKeySequence::Open, this, [this] {
        if (!maybeSave()) return;
        const QString p = QFileDialog::getOpenFileName(this, tr("Open project"), {}, tr("RigTransfer projects (*.rtproj)"));
        if (!p.isEmpty()) openProject(p);
    });
    m_recentMenu = file->addMenu(tr("Open &recent"));
    rebuildRecentMenu();
    file->addAction(tr("&Save"), QKeySequence::Save, this, [this] { save(); });
    file->addAction(tr("Save &as…"), QKeySequence::SaveAs, this, [this] { saveAs(); });
    file->addSeparator();
    file->addAction(tr("Load &source…"), this, [this] { goToStep(0); m_pages->currentWidget()->findChildren<QPushButton*>().value(0)->click(); });
    file->addAction(tr("Load &target…"), this, [this] { goToStep(0); m_pages->currentWidget()->findChildren<QPushButton*>().value(1)->click(); });
    file->addSeparator();
    file->addAction(tr("&Import markers…"), this, [this] {
        const QString p = QFileDialog::getOpenFileName(this, tr("Import marker pairs"), {}, tr("Marker files (*.json);;All files (*)"));
        if (!p.isEmpty()) importMarkers(p);
    });
    file->addAction(tr("E&xport markers…"), this, [this] {
        const QString p = QFileDialog::getSaveFileName(this, tr("Export marker pairs"), {}, tr("Marker files (*.json)"));
        if (!p.isEmpty()) exportMarkers(p);
    });
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, this, &QWidget::close);

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = m_doc->undoStack()->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence("Ctrl+Z"));
    QAction* redo = m_doc->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setShortcuts({QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")});
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    QAction* del = edit->addAction(tr("&Delete selected pairs"), this, [this] {
        std::vector<int> rows;
        for (const auto& i : m_markerTable->selectionModel()->selectedRows()) rows.push_back(i.row());
        if (rows.empty() && m_doc->selectedPair() >= 0) rows.push_back(m_doc->selectedPair());
        commands::removeMarkerPairs(*m_doc, rows);
    });
    del->setShortcut(QKeySequence::Delete);
    m_moveMode = edit->addAction(tr("&Move markers (click moves the selected pair's marker)"));
    m_moveMode->setObjectName("moveMarkerMode");
    m_moveMode->setCheckable(true);
    m_moveMode->setShortcut(QKeySequence("M"));
    m_moveMode->setToolTip(tr("Move mode: a click in a view moves the selected pair's marker there (as Alt+click does)"));
    connect(m_moveMode, &QAction::toggled, this, [this](bool on) {
        log(on ? tr("move mode: a click moves the selected pair's marker (M ends it)") : tr("move mode ended"));
        refreshStatus();
    });
    m_symmetric = edit->addAction(tr("&Symmetric placement (a pair also places its mirror image)"));
    m_symmetric->setObjectName("symmetricPlacement");
    m_symmetric->setCheckable(true);
    m_symmetric->setShortcut(QKeySequence("Shift+M"));
    connect(m_symmetric, &QAction::toggled, this, [this](bool on) { if (on) logMirrorPlanes(); });
    edit->addAction(tr("Clear pending pick"), QKeySequence("Ctrl+Backspace"), this, [this] {
        m_pendingSource = m_pendingTarget = -1;
        refreshMarkers();
    });

    QMenu* view = menuBar()->addMenu(tr("&View"));
    QAction* link = view->addAction(tr("&Link cameras"));
    link->setCheckable(true);
    link->setShortcut(QKeySequence("Ctrl+L"));
    connect(link, &QAction::toggled, this, [this](bool on) { m_sourceView->linkCamera(on ? m_targetView : nullptr); });
    QAction* skel = view->addAction(tr("&Skeleton overlay"));
    skel->setCheckable(true);
    skel->setChecked(true);
    skel->setShortcut(QKeySequence("Ctrl+K"));
    connect(skel, &QAction::toggled, this, [this](bool on) { m_sourceView->setSkeletonVisible(on); m_targetView->setSkeletonVisible(on); });
    QAction* cand = view->addAction(tr("&Candidates"));
    cand->setCheckable(true);
    cand->setChecked(true);
    connect(cand, &QAction::toggled, this, [this](bool on) { m_sourceView->setCandidatesVisible(on); m_targetView->setCandidatesVisible(on); });
    view->addAction(tr("&Reset both views"), QKeySequence("Ctrl+0"), this, [this] { m_sourceView->resetView(); m_targetView->resetView(); });
    QAction* frame = view->addAction(tr("&Frame selected (marker pair, joint, else all)"), this, &MainWindow::frameSelected);
    frame->setObjectName("frameSelected");
    frame->setShortcuts({QKeySequence(Qt::Key_Period), QKeySequence(Qt::KeypadModifier | Qt::Key_Period)});
    view->addSeparator();
    for (auto* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());
    view->addSeparator();
    view->addAction(tr("Reset &layout"), this, &MainWindow::resetLayout);

    QMenu* steps = menuBar()->addMenu(tr("&Steps"));
    for (int i = 0; i < kStepCount; ++i)
        steps->addAction(QString("&%1 %2").arg(i + 1).arg(tr(kStepTitles[i])), QKeySequence(QString("Alt+%1").arg(i + 1)), this,
                         [this, i] { goToStep(i); });
    steps->addSeparator();
    steps->addAction(tr("Run this step's stage"), QKeySequence("Ctrl+Return"), this, [this] {
        if (m_step == 1) runCandidates();
        else if (m_step == 3) runCorrespondence();
        else if (m_step == 4) runTransfer();
    });
    steps->addAction(tr("Cancel the running stage"), this, [this] { m_worker->cancel(); });

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Keyboard and mouse…"), QKeySequence::HelpContents, this, [this] {
        QMessageBox box(QMessageBox::NoIcon, tr("Keyboard and mouse"), shortcutsText(), QMessageBox::Close, this);
        box.setStyleSheet("QLabel { font-family: monospace; }");
        box.exec();
    });
}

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
    m_loadSummary->setText(tr("Source: %1\nTarget: %2")
                               .arg(s ? tr("%1 (%2 welded vertices, %3 joints, %4 clips)").arg(QString::fromStdString(s->path)).arg(s->welded.mesh.vertexCount()).arg(s->character.skeleton.jointCount()).arg(s->character.animations.size()) : tr("not loaded"))
                               .arg(t ? tr("%1 (%2 welded vertices)").arg(QString::fromStdString(t->path)).arg(t->welded.mesh.vertexCount()) : tr("not loaded")));
    {
        const QSignalBlocker b(m_clip), b2(m_heatJoint);
        m_clip->clear();
        m_clip->addItem(tr("(bind pose)"));
        m_heatJoint->clear();
        m_heatJoint->addItem(tr("(none)"));
        if (s) {
            for (const auto& a : s->character.animations) m_clip->addItem(QString::fromStdString(a.name));
            for (const auto& j : s->character.skeleton.joints) m_heatJoint->addItem(QString::fromStdString(j.name));
        }
    }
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
    m_sourceView->setCandidates(p.sourceCandidates.heads);
    m_targetView->setCandidates(p.targetCandidates.heads);
    m_sourceView->setClusters(p.sourceCandidates.clusterOf);
    m_targetView->setClusters(p.targetCandidates.clusterOf);
    if (m_clusterColors && m_clusterColors->isChecked())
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
    if (m_pairSummary) {
        QString pend;
        if (m_pendingSource >= 0) pend = tr(" — source vertex %1 waits for its target").arg(m_pendingSource);
        if (m_pendingTarget >= 0) pend = tr(" — target vertex %1 waits for its source").arg(m_pendingTarget);
        m_pairSummary->setText(tr("%1 pairs%2").arg(pairs.size()).arg(pend));
    }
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
        b->setText(QString("%1 %2%3").arg(i + 1).arg(tr(kStepTitles[i])).arg(mark));
        b->setToolTip(m_doc->isStale(st) ? tr("Result is stale: an earlier input changed") : tr("Go to step %1 (Alt+%1)").arg(i + 1));
    }
    refreshStatus();
    const QString why = nextBlockedReason();
    m_next->setEnabled(why.isEmpty() && m_step + 1 < kStepCount);
    m_reason->setText(why);
    m_back->setEnabled(m_step > 0);
    const bool busy = m_worker->isRunning();
    const bool loaded = m_doc->source() && m_doc->target();
    m_runCandidates->setEnabled(!busy && loaded && hasCandidatesStage());
    m_runCorr->setEnabled(!busy && loaded && m_doc->project().markers.size() >= 3);
    m_runTransfer->setEnabled(!busy && hasTransferStage() && m_doc->hasResult(Stage::Correspondence));
    m_exportButton->setEnabled(!busy && m_doc->hasResult(Stage::Transfer));
    m_exportPage->transferButton()->setVisible(!m_doc->hasResult(Stage::Transfer));
    m_exportPage->transferButton()->setEnabled(!busy && hasTransferStage() && m_doc->hasResult(Stage::Correspondence));
    m_stageNote[1]->setText(hasCandidatesStage() ? QString() : tr("The candidate stage is not part of this build yet: Ctrl+click any vertex to pair."));
    m_stageNote[3]->setText((m_doc->isStale(Stage::Correspondence) ? tr("Result is stale. ") : QString()) +
                            (hasCorrespondenceStage() ? QString() : tr("The fitted correspondence is not part of this build yet: the closest-point baseline is used.")));
    m_stageNote[4]->setText(hasTransferStage() ? (m_doc->isStale(Stage::Transfer) ? tr("Result is stale.") : QString())
                                               : tr("The skeleton and skin transfer stage is not part of this build yet."));
    if (m_transferSummary) {
        const auto& r = m_doc->state().transferred;
        m_transferSummary->setText(r ? tr("Rigged target: %1 joints, %2 clips").arg(r->skeleton.jointCount()).arg(r->animations.size()) : tr("No transfer yet."));
    }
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

// ---- stages ------------------------------------------------------------------------------------

bool MainWindow::startLoad(const QString& source, const QString& target,
                           std::function<void(std::shared_ptr<const LoadedCharacter>, std::shared_ptr<const LoadedCharacter>)> apply) {
    return m_worker->start(tr("Load"), [source, target, apply](const rt::Progress& pr) -> std::function<void()> {
        std::shared_ptr<const LoadedCharacter> s, t;
        if (!source.isEmpty()) s = loadOne(source, pr.sub(0, 0.5));
        if (!target.isEmpty()) t = loadOne(target, pr.sub(0.5, 1.0));
        pr.update(1.0, "done");
        return [apply, s, t] { apply(s, t); };
    });
}

bool MainWindow::loadInput(int side, const QString& path) {
    return startLoad(side == 0 ? path : QString(), side == 1 ? path : QString(), [this, side](auto s, auto t) {
        auto lc = side == 0 ? s : t;
        const int had = m_doc->project().markers.size();
        const commands::KeptMarkers kept = commands::setInput(*m_doc, side, lc);
        if (had > 0) logKeptMarkers(kept, side);
        log(tr("loaded %1: %2 vertices, %3 triangles, %4 joints (%5 ms)")
                .arg(QString::fromStdString(lc->path)).arg(lc->character.vertexCount()).arg(lc->character.faceCount())
                .arg(lc->character.skeleton.jointCount()).arg(lc->loadMs, 0, 'f', 0));
        for (const auto& w : lc->character.warnings) log(tr("  import warning: %1").arg(QString::fromStdString(w)));
    });
}

bool MainWindow::loadInputs(const QString& source, const QString& target) {
    return startLoad(source, target, [this](auto s, auto t) {
        m_doc->undoStack()->beginMacro(tr("Load source and target"));
        const int had = m_doc->project().markers.size();
        const commands::KeptMarkers keptS = commands::setInput(*m_doc, 0, s);
        const commands::KeptMarkers keptT = commands::setInput(*m_doc, 1, t);
        m_doc->undoStack()->endMacro();
        if (had > 0) logKeptMarkers({keptT.kept, keptS.dropped + keptT.dropped}, 2);
        for (auto& lc : {s, t}) {
            log(tr("loaded %1: %2 vertices, %3 triangles, %4 joints, %5 clips (%6 ms)")
                    .arg(QString::fromStdString(lc->path)).arg(lc->character.vertexCount()).arg(lc->character.faceCount())
                    .arg(lc->character.skeleton.jointCount()).arg(lc->character.animations.size()).arg(lc->loadMs, 0, 'f', 0));
            for (const auto& w : lc->character.warnings) log(tr("  import warning: %1").arg(QString::fromStdString(w)));
        }
    });
}

bool MainWindow::runCandidates() {
#ifdef RT_HAVE_CANDIDATES
    if (!m_doc->source() || !m_doc->target()) return false;
    const TriMesh src = m_doc->source()->welded.mesh;
    const TriMesh tgt = m_doc->target()->welded.mesh;
    CandidateParams ps = m_doc->project().candidateParams;
    CandidateParams pt = ps;
    ps.count = 2 * pt.count;  // method: the source gets 2k candidates, the target k
    const quint64 basis = m_doc->currentBasis(Stage::Candidates);
    Document* doc = m_doc;
    return m_worker->start(tr("Candidates"), [=](const rt::Progress& pr) -> std::function<void()> {
        CandidateResult rs = computeCandidates(src, ps, pr.sub(0, 0.66));
        CandidateResult rt = computeCandidates(tgt, pt, pr.sub(0.66, 1.0));
        return [doc, rs, rt, basis] { commands::applyCandidates(*doc, rs, rt, basis); };
    });
#else
    reportFailure(tr("Candidates"), tr("The candidate stage is not part of this build yet."));
    return false;
#endif
}

std::string MainWindow::effectiveCorrespondenceMethod() const {
    return hasCorrespondenceStage() && m_doc->project().correspondenceMethod == "fitted" ? "fitted" : "closest";
}

bool MainWindow::runCorrespondence() {
    if (!m_doc->source() || !m_doc->target()) return false;
    const auto source = m_doc->state().source;  // shared, immutable: no copy needed
    const TriMesh tgt = m_doc->target()->welded.mesh;
    const MarkerSet markers = m_doc->project().markers;
    const CorrespondenceParams params = m_doc->project().correspondenceParams;
    const bool fitted = effectiveCorrespondenceMethod() == "fitted";
#ifdef RT_HAVE_TRANSFER
    const TransferParams transfer = transferParamsOf(m_doc->project(), fitted);
#endif
    const quint64 basis = m_doc->currentBasis(Stage::Correspondence);
    Document* doc = m_doc;
    const StageFiles files = stageFiles(*m_doc);
    const auto work = [=](const rt::Progress& pr) -> std::function<void()> {
        // The source posed onto the target first, as the transfer will pose it (same parameters): the
        // correspondence handed to step 5 is then the one transferRig would compute itself.
        TriMesh src = source->welded.mesh;
        std::shared_ptr<const Character> posed;
        QString poseNote;
#ifdef RT_HAVE_TRANSFER
        if (fitted && source->character.isRigged()) {  // the baseline never poses the source
            pr.update(0.0, "pose fit");
            PreparedSource prepared =
                prepareSource(source->character, source->welded, weldedWeights(source->character, source->welded), tgt,
                              markers, transfer, pr.sub(0.0, 0.1));
            src = prepared.surface.mesh;
            if (prepared.prefit.posed) posed = std::make_shared<const Character>(std::move(prepared.character));
            poseNote = poseFitSummary(prepared.prefit, source->character.skeleton, transfer.prefit.enabled);
            for (const auto& w : prepared.prefit.warnings)
                poseNote += QObject::tr("\n  pose fit warning: %1").arg(QString::fromStdString(w));
        }
#endif
        const rt::Progress rest = pr.sub(poseNote.isEmpty() ? 0.0 : 0.1, 1.0);
        CorrespondenceResult r;
        if (fitted) {
#ifdef RT_HAVE_CORRESPONDENCE
            r = computeCorrespondence(src, tgt, markers, params, rest);
#endif
        } else {
            rest.update(0.05, "closest points");
            r = closestPointCorrespondence(src, tgt, markers);
        }
        if (r.markerResidual.empty()) {
            // Marker residual: distance of each aligned source marker from its target marker (bbox-diag units).
            const double diag = std::max(1e-12, boundingBoxDiagonal(tgt.V));
            for (const auto& m : markers.pairs) {
                const Eigen::Vector4d x = r.alignment * src.V.row(m.source).transpose().homogeneous();
                r.markerResidual.push_back((x.head<3>() - tgt.V.row(m.target).transpose()).norm() / diag);
            }
        }
        pr.update(1.0, "done");
        return [this, doc, r, basis, posed, poseNote] {
            if (!poseNote.isEmpty()) log(tr("  %1").arg(poseNote));
            commands::applyCorrespondence(*doc, r, basis, posed);
        };
    };
    return m_worker->start(tr("Correspondence"), [work, files](const rt::Progress& pr) {
        return namingInputs(files, [&] { return work(pr); });
    });
}

int MainWindow::jointBeingPlaced() const {
    const auto& rig = m_doc->state().transferred;
    return rig && m_placeJoint ? rig->skeleton.find(m_placeJoint->currentText().toStdString()) : -1;
}

void MainWindow::refreshJointEditor() {
    if (!m_placeJoint) return;
    const auto& rig = m_doc->state().transferred;
    const QString current = m_placeJoint->currentText();
    {
        const QSignalBlocker block(m_placeJoint);
        QStringList names;
        if (rig)
            for (const Joint& j : rig->skeleton.joints) names << QString::fromStdString(j.name);
        QStringList shown;
        for (int i = 0; i < m_placeJoint->count(); ++i) shown << m_placeJoint->itemText(i);
        if (shown != names) {
            m_placeJoint->clear();
            m_placeJoint->addItems(names);
            const int keep = names.indexOf(current);
            m_placeJoint->setCurrentIndex(keep >= 0 ? keep : (names.isEmpty() ? -1 : 0));
        }
    }
    const int j = jointBeingPlaced();
    m_placeJoint->setEnabled(rig != nullptr);
    m_targetView->setHighlightedJoint(m_step == 4 ? j : -1);  // the joint being placed, on step 5
    for (int k = 0; k < 3; ++k) {
        const QSignalBlocker block(m_jointPos[k]);
        m_jointPos[k]->setEnabled(j >= 0);
        m_jointPos[k]->setValue(j >= 0 ? rig->skeleton.joints[j].globalBind(k, 3) : 0.0);
    }
}

bool MainWindow::runTransfer() {
#ifdef RT_HAVE_TRANSFER
    if (!m_doc->source() || !m_doc->target()) return false;
    const auto src = m_doc->state().source;  // shared, immutable: no copy needed
    const auto tgt = m_doc->state().target;
    const MarkerSet markers = m_doc->project().markers;
    TransferParams params = transferParamsOf(m_doc->project(), effectiveCorrespondenceMethod() == "fitted");
    // The correspondence of step 4 (current, or Transfer would be disabled), not a second computation.
    if (m_doc->project().hasCorrespondence && !m_doc->isStale(Stage::Correspondence)) params.givenCorrespondence = m_doc->project().correspondence;
    const bool poseFitOn = params.prefit.enabled && params.correspondence == CorrespondenceMethod::Fitted;
    const quint64 basis = m_doc->currentBasis(Stage::Transfer);
    Document* doc = m_doc;
    const StageFiles files = stageFiles(*m_doc);
    const auto work = [=](const rt::Progress& pr) -> std::function<void()> {
        auto res = std::make_shared<TransferResult>(transferRig(src->character, tgt->character, markers, params, pr));
        auto rig = std::make_shared<const Character>(res->character);
        return [this, doc, rig, res, basis, src, poseFitOn] {
            for (const auto& t : res->timings)
                log(tr("  %1: %2 s").arg(QString::fromStdString(t.stage)).arg(t.seconds, 0, 'f', 3));
            for (const auto& w : res->warnings) log(tr("  warning: %1").arg(QString::fromStdString(w)));
            log(tr("  %1 matched, %2 inpainted, %3 unreached vertices; %4 joints fitted on geometry")
                    .arg(res->matchedVertices).arg(res->inpaintedVertices).arg(res->unreachedVertices).arg(res->jointsFromGeometry));
            log(tr("  %1").arg(poseFitSummary(res->prefit, src->character.skeleton, poseFitOn)));
            if (!res->markerSlides.empty()) {
                QStringList moved;
                for (const auto& [name, d] : res->markerSlides)
                    moved << tr("%1 %2").arg(QString::fromStdString(name)).arg(d, 0, 'f', 3);
                log(tr("  slid along their bones by the markers (marker pull): %1").arg(moved.join(", ")));
            }
            const bool recomputed = m_recomputing && !doc->isDirty() && doc->undoStack()->count() == 0;
            commands::applyTransfer(*doc, rig, basis, res->reliability);
            // A reopened project's rig made again is no edit: no undo step, no unsaved changes.
            if (recomputed) doc->undoStack()->clear();
            m_recomputing = false;
        };
    };
    return m_worker->start(tr("Transfer"), [work, files](const rt::Progress& pr) {
        return namingInputs(files, [&] { return work(pr); });
    });
#else
    reportFailure(tr("Transfer"), tr("The skeleton and skin transfer stage is not part of this build yet."));
    return false;
#endif
}

bool MainWindow::exportResult(const QString& path) {
    const auto rig = m_doc->state().transferred;
    if (!rig) {
        reportFailure(tr("Export"), tr("Nothing to export: run the transfer first."));
        return false;
    }
    const QString chosen = resolvedExportPath(path);
    if (chosen.isEmpty()) return false;  // the dialog was cancelled
    if (chosen != m_exportPath->text()) {
        m_exportPath->setText(chosen);
        emit m_exportPage->settingsEdited();
    }
    ExportOptions opt;
    opt.maxInfluences = m_doc->project().exportSettings.maxInfluences;
    const std::string p = chosen.toStdString();
    return m_worker->start(tr("Export"), [rig, opt, p, this](const rt::Progress& pr) -> std::function<void()> {
        pr.update(0.1, "writing");
        saveCharacter(*rig, p, opt);
        const QString qp = QString::fromStdString(p);
        return [this, qp] { log(tr("exported %1").arg(qp)); };
    });
}

QString MainWindow::chooseSaveFile(const QString& title, const QString& proposal, const QString& filter, const QString& suffix) {
    return m_saveChooser ? m_saveChooser(title, proposal, filter) : askSaveFileName(this, title, proposal, filter, suffix);
}

QString MainWindow::resolvedExportPath(const QString& path) {
    const QString format = QString::fromStdString(m_doc->project().exportSettings.format);
    QString p = path;
    if (p.isEmpty()) {
        const QString target = m_doc->target() ? QString::fromStdString(m_doc->target()->path) : QString();
        const QString proposal = m_exportPath->text().isEmpty() ? proposedExportPath(target, format)
                                                                : withExportSuffix(m_exportPath->text(), format);
        p = chooseSaveFile(tr("Export rigged target"), proposal,
                           tr("glTF binary (*.glb);;glTF (*.gltf);;Collada (*.dae);;FBX (*.fbx)"), format);
    }
    return withExportSuffix(p, format);
}

bool MainWindow::importMarkers(const QString& path) {
    if (!m_doc->source() || !m_doc->target()) {
        reportFailure(tr("Import markers"), tr("Load the source and the target first."));
        return false;
    }
    try {
        std::vector<std::string> warnings;
        const MarkerSet m = loadMarkers(path.toStdString(), m_doc->source()->welded.mesh, m_doc->target()->welded.mesh, &warnings);
        for (const auto& w : warnings) log(tr("  %1").arg(QString::fromStdString(w)));
        m_pendingSource = m_pendingTarget = -1;
        commands::setMarkers(*m_doc, m, tr("Import %1 marker pairs from %2").arg(m.size()).arg(QFileInfo(path).fileName()));
        log(tr("imported %1 marker pairs from %2").arg(m.size()).arg(path));
        return true;
    } catch (const std::exception& e) {
        reportFailure(tr("Import markers"), QString::fromUtf8(e.what()));
        return false;
    }
}

bool MainWindow::exportMarkers(const QString& path) {
    try {
        MarkerFileInfo info;
        if (m_doc->source()) info.source = QFileInfo(QString::fromStdString(m_doc->source()->path)).fileName().toStdString();
        if (m_doc->target()) info.target = QFileInfo(QString::fromStdString(m_doc->target()->path)).fileName().toStdString();
        info.comment = "written by RigTransfer";
        saveMarkers(m_doc->project().markers, path.toStdString(), info);
        log(tr("exported %1 marker pairs to %2").arg(m_doc->project().markers.size()).arg(path));
        return true;
    } catch (const std::exception& e) {
        reportFailure(tr("Export markers"), QString::fromUtf8(e.what()));
        return false;
    }
}

// ---- files -------------------------------------------------------------------------------------

bool MainWindow::openProject(const QString& path) {
    Project p;
    try {
        p = loadProject(path.toStdString());
    } catch (const std::exception& e) {
        reportFailure(tr("Open project"), QString::fromUtf8(e.what()));
        return false;
    }
    // Inputs that moved: ask the user where they are now.
    for (std::string* input : {&p.sourcePath, &p.targetPath}) {
        if (input->empty() || std::filesystem::exists(*input)) continue;
        const QString missing = QString::fromStdString(*input);
        if (m_quiet && !m_locator) {
            reportFailure(tr("Open project"), tr("input file is missing: %1").arg(missing));
            return false;
        }
        const QString found = m_locator ? m_locator(missing, QFileInfo(path).absolutePath())
                                        : QFileDialog::getOpenFileName(
                                              this, tr("Locate %1").arg(QFileInfo(missing).fileName()),
                                              QFileInfo(path).absolutePath(),
                                              QString("%1;;All files (*)").arg(QFileInfo(missing).fileName()));
        if (found.isEmpty()) {
            reportFailure(tr("Open project"), tr("input file is missing: %1").arg(QString::fromStdString(*input)));
            return false;
        }
        *input = found.toStdString();
    }
    const QString abs = QFileInfo(path).absoluteFilePath();
    return startLoad(QString::fromStdString(p.sourcePath), QString::fromStdString(p.targetPath), [this, p, abs](auto s, auto t) {
        DocState st;
        st.project = p;
        st.source = s;
        st.target = t;
        // Cached results must still fit the meshes (a changed file invalidates them).
        auto fits = [](const CandidateResult& c, const LoadedCharacter* lc) {
            if (!lc) return c.heads.empty();
            const int n = lc->welded.mesh.vertexCount();
            for (int h : c.heads) if (h < 0 || h >= n) return false;
            return c.clusterOf.empty() || static_cast<int>(c.clusterOf.size()) == n;
        };
        if (!fits(st.project.sourceCandidates, s.get()) || !fits(st.project.targetCandidates, t.get())) {
            log(tr("cached candidates do not fit the meshes any more: dropped"));
            st.project.sourceCandidates = {};
            st.project.targetCandidates = {};
        }
        if (st.project.hasCorrespondence && (!t || static_cast<int>(st.project.correspondence.targetToSource.size()) != t->welded.mesh.vertexCount())) {
            log(tr("cached correspondence does not fit the target any more: dropped"));
            st.project.hasCorrespondence = false;
            st.project.correspondence = {};
        }
        if (s) {  // the weight touch-up kept in the project, applied when the transfer runs again
            st.weightEdits = indexedWeightEdits(st.project.weightEdits, s->character.skeleton);
            if (!st.weightEdits.empty()) log(tr("%1 touched-up vertices' weights kept from the project").arg(st.weightEdits.size()));
        }
        st.candidatesStamp = st.candidatesBasis = 1;
        st.correspondenceStamp = st.correspondenceBasis = 2;
        m_doc->reset(st, abs);
        if (abs == QFileInfo(autosavePath()).absoluteFilePath()) {
            // A recovered autosave: it belongs to the original project (if any) and is unsaved work.
            m_doc->setFilePath(QSettings().value("autosave/original").toString());
            m_doc->undoStack()->resetClean();
            refreshTitle();
            log(tr("recovered unsaved work from %1").arg(abs));
        } else {
            addRecent(abs);
            log(tr("opened %1").arg(abs));
        }
        goToStep(p.wizardStep);
        // The project keeps the correspondence, not the rig: past step 4 the transfer is made again.
        if (p.wizardStep >= 4 && m_doc->project().hasCorrespondence && hasTransferStage())
            QTimer::singleShot(0, this, [this] {
                if (m_doc->state().transferred || !m_doc->project().hasCorrespondence) return;
                log(tr("the project keeps the correspondence, not the rig: transferring again"));
                m_recomputing = true;
                if (!runTransfer()) m_recomputing = false;
            });
    });
}

bool MainWindow::saveProjectAs(const QString& path) {
    try {
        const_cast<Project&>(m_doc->project()).wizardStep = m_step;  // UI position only, not an undoable edit
        m_doc->save(QFileInfo(path).absoluteFilePath());
        addRecent(QFileInfo(path).absoluteFilePath());
        QFile::remove(autosavePath());
        log(tr("saved %1").arg(path));
        return true;
    } catch (const std::exception& e) {
        reportFailure(tr("Save"), QString::fromUtf8(e.what()));
        return false;
    }
}

bool MainWindow::save() { return m_doc->filePath().isEmpty() ? saveAs() : saveProjectAs(m_doc->filePath()); }

bool MainWindow::saveAs() {
    QString p = QFileDialog::getSaveFileName(this, tr("Save project"), m_doc->filePath(), tr("RigTransfer projects (*.rtproj)"));
    if (p.isEmpty()) return false;
    if (!p.endsWith(".rtproj")) p += ".rtproj";
    return saveProjectAs(p);
}

bool MainWindow::maybeSave() {
    if (!m_doc->isDirty() || m_quiet) return true;
    const auto r = QMessageBox::warning(this, tr("Unsaved changes"), tr("The project has unsaved changes. Save them?"),
                                        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (r == QMessageBox::Save) return save();
    return r == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (!maybeSave()) {
        e->ignore();
        return;
    }
    m_worker->cancel();
    m_worker->waitForDone();
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
    QFile::remove(autosavePath());
    e->accept();
}

void MainWindow::addRecent(const QString& path) {
    QSettings s;
    QStringList r = s.value("recentFiles").toStringList();
    r.removeAll(path);
    r.prepend(path);
    while (r.size() > 8) r.removeLast();
    s.setValue("recentFiles", r);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    m_recentMenu->clear();
    const QStringList r = QSettings().value("recentFiles").toStringList();
    for (const QString& p : r)
        m_recentMenu->addAction(QFileInfo(p).fileName(), this, [this, p] { if (maybeSave()) openProject(p); })->setToolTip(p);
    m_recentMenu->setEnabled(!r.isEmpty());
}

QString MainWindow::autosavePath() const {
    const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
    QDir().mkpath(dir);
    return dir + "/autosave.rtproj";
}

void MainWindow::autosave() {
    if (!m_doc->isDirty()) return;
    try {
        m_doc->saveCopy(autosavePath());
        QSettings().setValue("autosave/original", m_doc->filePath());
        log(tr("autosaved to %1").arg(autosavePath()));
    } catch (const std::exception& e) {
        log(tr("autosave failed: %1").arg(QString::fromUtf8(e.what())));
    }
}

void MainWindow::offerRecovery() {
    const QString p = autosavePath();
    if (!QFileInfo::exists(p)) return;
    const auto r = QMessageBox::question(this, tr("Recover unsaved work?"),
                                         tr("RigTransfer did not close normally. Recover the autosaved project from %1?")
                                             .arg(QFileInfo(p).lastModified().toString()));
    if (r == QMessageBox::Yes) recoverAutosave();
    else QFile::remove(p);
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

bool MainWindow::recoverAutosave() {
    const QString p = autosavePath();
    return QFileInfo::exists(p) && openProject(p);
}

}  // namespace rt::ui
