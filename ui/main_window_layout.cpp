// MainWindow's frame: the step bar, the two views, the step pages with Back/Next, the docks and the menus.
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSplitter>
#include <QStackedWidget>
#include <QStandardItemModel>
#include <QTableView>
#include <QToolButton>
#include <QUndoView>
#include <QVBoxLayout>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/models/marker_table_model.h"
#include "ui/panels/character_panel.h"
#include "ui/steps/candidates_page.h"
#include "ui/steps/correspondence_page.h"
#include "ui/steps/export_page.h"
#include "ui/steps/load_page.h"
#include "ui/steps/markers_page.h"
#include "ui/steps/preview_page.h"
#include "ui/steps/transfer_page.h"
#include "ui/viewports/vtk_viewport.h"
#include "ui/workers/stage_worker.h"

namespace rt::ui {

namespace {

QDockWidget* addDock(QMainWindow* w, const QString& title, const QString& name, QWidget* content, Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, w);
    d->setObjectName(name);
    d->setWidget(content);
    w->addDockWidget(area, d);
    return d;
}

/// The colouring menu offers only what the view can show ("Textured" only for a file with a texture).
void offerColorModes(QComboBox* mode, const VtkViewport* view) {
    // Only what the view has to show is offered ("Textured" only for a file with a texture).
    static const char* missing[VtkViewport::kColorModeCount] = {
        "", QT_TR_NOOP("This file has no texture"), QT_TR_NOOP("Compute the candidates first (step 2)"),
        QT_TR_NOOP("Choose a joint (weights) or tick the residual heat map (step 4)"), QT_TR_NOOP("No skin weights here yet"),
        QT_TR_NOOP("No skin weights here yet"), QT_TR_NOOP("After the transfer (step 5), on the target")};
    auto* items = qobject_cast<QStandardItemModel*>(mode->model());
    for (int i = 0; items && i < VtkViewport::kColorModeCount; ++i) {
        const bool can = view->canShow(static_cast<VtkViewport::ColorMode>(i));
        items->item(i)->setEnabled(can || i == 0);
        items->item(i)->setToolTip(can ? QString() : MainWindow::tr(missing[i]));
    }
}

}  // namespace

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
    auto offer = [mode, view] { offerColorModes(mode, view); };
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
    buildStepBar(col);
    buildViews(col);
    buildPageArea(col);
    setCentralWidget(central);
    buildDocks();
    connectViews();
    resize(1500, 950);
}

void MainWindow::buildStepBar(QVBoxLayout* col) {
    auto* stepBar = new QHBoxLayout;
    for (int i = 0; i < kStepCount; ++i) {
        auto* b = new QToolButton;
        b->setText(QString("%1 %2").arg(i + 1).arg(stepTitle(i)));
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
}

void MainWindow::buildViews(QVBoxLayout* col) {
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
}

void MainWindow::buildPageArea(QVBoxLayout* col) {
    m_pages = new QStackedWidget;
    buildStepPages();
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
}

void MainWindow::buildStepPages() {
    m_loadPage = new LoadPage(stepTitle(0), m_doc, m_worker);
    connect(m_loadPage, &LoadPage::loadRequested, this, &MainWindow::loadInput);
    m_candidatesPage = new CandidatesPage(stepTitle(1), m_doc, m_worker);
    connect(m_candidatesPage, &CandidatesPage::runRequested, this, &MainWindow::runCandidates);
    connect(m_candidatesPage->clusterColors(), &QCheckBox::toggled, this, [this](bool on) {
        for (auto* v : {m_sourceView, m_targetView}) v->setColorMode(on ? VtkViewport::ColorMode::Clusters : VtkViewport::ColorMode::Shaded);
    });
    m_markersPage = new MarkersPage(stepTitle(2), m_doc, m_worker);
    connect(m_markersPage, &MarkersPage::suggestRequested, this, &MainWindow::suggestPairs);
    connect(m_markersPage, &MarkersPage::acceptRequested, this, &MainWindow::acceptSuggestedPairs);
    m_correspondencePage = new CorrespondencePage(stepTitle(3), m_doc, m_worker);
    connect(m_correspondencePage, &CorrespondencePage::runRequested, this, &MainWindow::runCorrespondence);
    connect(m_correspondencePage->residualHeat(), &QCheckBox::toggled, this, &MainWindow::setResidualHeat);
    m_transferPage = new TransferPage(stepTitle(4), m_doc, m_worker);
    connect(m_transferPage, &TransferPage::runRequested, this, &MainWindow::runTransfer);
    connect(m_transferPage, &TransferPage::jointChosen, this, &MainWindow::refreshJointEditor);
    m_previewPage = new PreviewPage(stepTitle(5), m_doc, m_worker, m_targetView, [this] { return m_heatJointIndex; });
    connectPreviewPage();
    m_exportPage = new ExportPage(stepTitle(6), m_doc, m_worker);
    connect(m_exportPage, &ExportPage::browseRequested, this, [this] {
        const QString p = resolvedExportPath({});
        if (!p.isEmpty()) m_exportPage->setPath(p);
    });
    connect(m_exportPage, &ExportPage::exportRequested, this, [this] { exportResult(m_exportPage->path()); });
    connect(m_exportPage, &ExportPage::transferRequested, this, [this] {
        goToStep(4);
        runTransfer();
    });
    m_stepPages = {m_loadPage, m_candidatesPage, m_markersPage, m_correspondencePage, m_transferPage, m_previewPage, m_exportPage};
    for (StepPage* page : m_stepPages) m_pages->addWidget(page);
}

void MainWindow::buildDocks() {
    m_sourcePanel = new CharacterPanel(tr("source"));
    m_targetPanel = new CharacterPanel(tr("target"));
    m_sourcePanel->setObjectName("sourcePanel");
    m_targetPanel->setObjectName("targetPanel");
    m_sourcePanel->setMinimumWidth(230);
    m_targetPanel->setMinimumWidth(230);
    auto* ds = addDock(this, tr("Source"), "sourceDock", m_sourcePanel, Qt::LeftDockWidgetArea);
    auto* dt = addDock(this, tr("Target"), "targetDock", m_targetPanel, Qt::LeftDockWidgetArea);
    tabifyDockWidget(ds, dt);
    ds->raise();
    connect(m_sourcePanel, &CharacterPanel::jointSelected, this, [this](int j) { setHeatJoint(j); });
    addDock(this, tr("Markers"), "markerDock", buildMarkerBox(), Qt::RightDockWidgetArea);
    addDock(this, tr("Log"), "logDock", buildLogBox(), Qt::BottomDockWidgetArea);
    auto* undoView = new QUndoView(m_doc->undoStack());
    undoView->setEmptyLabel(tr("<project opened>"));
    addDock(this, tr("History"), "historyDock", undoView, Qt::RightDockWidgetArea);
}

void MainWindow::connectViews() {
    // Shift+click on a bone in either view shows that joint's weights (the skeletons share joint order).
    for (VtkViewport* v : {m_sourceView, m_targetView})
        connect(v, &VtkViewport::bonePicked, this, [this](int j) {
            setHeatJoint(j);
            m_transferPage->chooseJoint(j);  // step 5's editor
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
}

QWidget* MainWindow::buildMarkerBox() {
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
    return markerBox;
}

QWidget* MainWindow::buildLogBox() {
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
    return logBox;
}

void MainWindow::buildMenus() {
    buildFileMenu();
    buildEditMenu();
    buildViewMenu();
    QMenu* steps = menuBar()->addMenu(tr("&Steps"));
    for (int i = 0; i < kStepCount; ++i)
        steps->addAction(QString("&%1 %2").arg(i + 1).arg(stepTitle(i)), QKeySequence(QString("Alt+%1").arg(i + 1)), this,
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

void MainWindow::buildFileMenu() {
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
    file->addAction(tr("Load &source…"), this, [this] { goToStep(0); m_loadPage->chooseFile(0); });
    file->addAction(tr("Load &target…"), this, [this] { goToStep(0); m_loadPage->chooseFile(1); });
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
}

void MainWindow::buildEditMenu() {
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
}

void MainWindow::buildViewMenu() {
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
}

}  // namespace rt::ui
