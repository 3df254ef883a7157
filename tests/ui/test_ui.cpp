// The desktop application driven like a user: load the samples, compute candidates, pair markers by
// clicking in both viewports, undo/redo, save and reopen, run correspondence and transfer in the worker,
// cancel, fail, play a clip.
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QSpinBox>
#include <QTableView>
#include <QTemporaryDir>
#include <QUrl>
#include <QtTest>
#include <atomic>
#include <map>

#include "core/correspondence/closest_point.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/evaluation/target_maker.h"
#include "tests/support/shapes.h"
#include "tests/ui/ui_test_support.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/models/marker_table_model.h"
#include "ui/steps/transfer_page.h"
#include "ui/viewports/vtk_viewport.h"

using namespace rt;
using namespace rt::ui;

class TestUi : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_win;
    QTemporaryDir m_tmp;
    std::vector<std::pair<int, int>> m_clicked;  // (source, target) pairs created by clicks

    static QString sample(const char* name) { return QString(RT_SAMPLES_DIR) + "/" + name; }

    /// Candidates of `view` whose own pixel picks them (visible, not hidden behind the surface).
    static std::vector<int> visibleCandidates(VtkViewport* view) {
        std::vector<int> out;
        for (int c : view->candidates())
            if (view->pickAt(view->pixelOf(view->weldedPosition(c)), false) == c) out.push_back(c);
        return out;
    }

    void clickAt(VtkViewport* view, int vertex, Qt::KeyboardModifiers mods = Qt::NoModifier) {
        const QPoint p = view->pixelOf(view->weldedPosition(vertex));
        QVERIFY2(view->rect().contains(p), "the vertex projects inside the view");
        QTest::mouseClick(view, Qt::LeftButton, mods, p);
    }

private slots:
    void initTestCase() {
        QVERIFY(m_tmp.isValid());
        m_win = std::make_unique<MainWindow>();
        m_win->setQuietDialogs(true);
        QVERIFY(test::showActive(m_win.get()));
    }

    void windowFitsACommonScreen() {
        // With both dock columns and the wizard page shown, the window still fits a 1440×900 screen (it was
        // 2045 pixels wide when the page area sized itself to the widest of all pages).
        const QSize min = m_win->minimumSizeHint();
        qInfo("minimum size %d × %d", min.width(), min.height());
        QVERIFY(min.width() <= 1440);
        QVERIFY(min.height() <= 900);
    }

    void nextIsBlockedBeforeLoading() {
        QCOMPARE(m_win->currentStep(), 0);
        QVERIFY(m_win->nextBlockedReason().contains("source"));
    }

    void loadFailureLeavesProjectUnchanged() {
        QSignalSpy failed(m_win->worker(), &StageWorker::failed);
        const int undoCount = m_win->document()->undoStack()->count();
        QVERIFY(m_win->loadInput(0, "/nonexistent/walker.gltf"));
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(failed.count(), 1);
        QVERIFY2(m_win->lastError().contains("walker.gltf"), qPrintable(m_win->lastError()));
        QVERIFY(m_win->document()->source() == nullptr);
        QCOMPARE(m_win->document()->undoStack()->count(), undoCount);
    }

    void loadSamples() {
        QSignalSpy finished(m_win->worker(), &StageWorker::finished);
        QVERIFY(m_win->loadInputs(sample("m_naked.gltf"), sample("f_dress.obj")));
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(finished.count(), 1);
        const Document* d = m_win->document();
        QVERIFY(d->source() && d->target());
        const Character ref = loadCharacter(sample("m_naked.gltf").toStdString());
        QCOMPARE(d->source()->character.vertexCount(), ref.vertexCount());
        QCOMPARE(d->source()->character.skeleton.jointCount(), 46);
        QCOMPARE(d->target()->character.faceCount(), 924);
        QVERIFY(m_win->nextBlockedReason().isEmpty());
        QVERIFY(m_win->sourceView()->hasSurface() && m_win->targetView()->hasSurface());
        QVERIFY(m_win->windowTitle().contains("*"));  // dirty
    }

    void hostileInputsGiveAMessage() {
        // Issue 16: what the CLI refuses, the app reports in its dialog (here: lastError), naming the file.
        const QString huge = m_tmp.filePath("brackets.json");
        {
            QFile f(huge);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(QByteArray(50 << 20, '['));
        }
        QVERIFY(!m_win->importMarkers(huge));
        QVERIFY2(m_win->lastError().startsWith(huge + ": is 50.0 MB; a marker file is at most"), qPrintable(m_win->lastError()));
        QFile::remove(huge);
        const QString deep = m_tmp.filePath("deep.rtproj");
        {
            QFile f(deep);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("{\"format\": \"rigtransfer-project\", \"x\": " + QByteArray(1 << 20, '[') + QByteArray(1 << 20, ']') + "}");
        }
        QVERIFY(!m_win->openProject(deep));
        QVERIFY2(m_win->lastError().contains("deep.rtproj: nests arrays or objects more than 64"), qPrintable(m_win->lastError()));
        // A target vertex at 1e30: the load fails naming the vertex; the loaded target stays.
        const QString far = m_tmp.filePath("far.obj");
        {
            QFile in(sample("f_dress.obj")), out(far);
            QVERIFY(in.open(QIODevice::ReadOnly) && out.open(QIODevice::WriteOnly));
            bool replaced = false;
            for (const QByteArray& line : in.readAll().split('\n'))
                out.write(((!replaced && line.startsWith("v ")) ? (replaced = true, QByteArray("v 1e30 0 0")) : line) + "\n");
        }
        QVERIFY(m_win->loadInput(1, far));
        QVERIFY(test::waitForStage(m_win->worker()));
        QVERIFY2(m_win->lastError().contains("far.obj: vertex 0 of mesh 0 'f_dress' lies at (1e+30, 0, 0)"),
                 qPrintable(m_win->lastError()));
        QCOMPARE(m_win->document()->target()->character.faceCount(), 924);
        // Too few marker pairs: the message says which markers, no placeholder.
        if (m_win->document()->project().markers.size() < 3) {
            QVERIFY(m_win->runCorrespondence());
            QVERIFY(test::waitForStage(m_win->worker()));
            QVERIFY2(m_win->lastError().startsWith("the marker pairs (step 3): at least 3"), qPrintable(m_win->lastError()));
        }
    }

    void computeCandidatesInWorker() {
        m_win->goToStep(1);
        QVERIFY(!m_win->nextBlockedReason().isEmpty());
        QSignalSpy progress(m_win->worker(), &StageWorker::progress);
        QSignalSpy finished(m_win->worker(), &StageWorker::finished);
        QVERIFY(m_win->runCandidates());
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(finished.count(), 1);
        QVERIFY(progress.count() >= 1);
        const Project& p = m_win->document()->project();
        QVERIFY(p.sourceCandidates && p.targetCandidates);
        QCOMPARE(static_cast<int>(p.sourceCandidates->heads.size()), 2 * p.candidateParams.count);
        QCOMPARE(static_cast<int>(p.targetCandidates->heads.size()), p.candidateParams.count);
        QCOMPARE(m_win->sourceView()->candidates().size(), p.sourceCandidates->heads.size());
        QVERIFY(m_win->nextBlockedReason().isEmpty());
    }

    void stageRunsInItsOwnThread() {
        // The job runs on the stage's QThread, its result is applied on the GUI thread, one stage at a time.
        StageWorker worker;
        QThread* jobThread = nullptr;
        QString jobThreadName;
        QThread* applyThread = nullptr;
        std::atomic<bool> release{false};
        QSignalSpy finished(&worker, &StageWorker::finished);
        QVERIFY(worker.start("Probe", [&](const rt::Progress&) -> std::function<void()> {
            jobThread = QThread::currentThread();
            jobThreadName = jobThread->objectName();
            while (!release.load()) QThread::msleep(1);
            return [&] { applyThread = QThread::currentThread(); };
        }));
        QVERIFY(worker.isRunning());
        QVERIFY2(!worker.start("Second", [](const rt::Progress&) { return std::function<void()>(); }),
                 "a second stage waits for the first");
        release = true;
        QVERIFY(finished.wait(10000));
        QVERIFY(!worker.isRunning());
        QVERIFY(jobThread != nullptr);
        QVERIFY(jobThread != qApp->thread());
        QCOMPARE(jobThreadName, QString("stage: Probe"));
        QCOMPARE(applyThread, qApp->thread());
        // The next stage gets a thread of its own and the worker is free again.
        QSignalSpy failed(&worker, &StageWorker::failed);
        QVERIFY(worker.start("Failing", [](const rt::Progress&) -> std::function<void()> { throw rt::Error("no such thing"); }));
        QVERIFY(failed.wait(10000));
        QCOMPARE(failed.front().at(1).toString(), QString("no such thing"));
    }

    void stepPageStandsAlone() {
        // A step page needs only the document: an edited field is one undoable command, the project's
        // settings come back into the fields without a second one, and refresh() says what can run.
        Document doc;
        StageWorker worker;
        TransferPage page("Skeleton && skin", &doc, &worker);
        auto* pull = page.findChild<QDoubleSpinBox*>("markerPull");
        auto* poseFit = page.findChild<QCheckBox*>("poseFit");
        QVERIFY(pull && poseFit);
        QCOMPARE(pull->value(), TransferSettings{}.markerPull);
        pull->setValue(0.25);
        QCOMPARE(doc.project().transferSettings.markerPull, 0.25);
        QCOMPARE(doc.undoStack()->count(), 1);
        doc.undoStack()->undo();
        page.showParameters();
        QCOMPARE(pull->value(), TransferSettings{}.markerPull);
        TransferSettings t;
        t.poseFit = !t.poseFit;
        t.markerPull = 0.5;
        commands::setTransferSettings(doc, t);
        const int undoCount = doc.undoStack()->count();
        page.showParameters();
        QCOMPARE(pull->value(), 0.5);
        QCOMPARE(poseFit->isChecked(), t.poseFit);
        QCOMPARE(doc.undoStack()->count(), undoCount);  // showing is no edit
        page.refresh();
        auto* run = page.findChild<QPushButton*>();
        QVERIFY(run);
        QVERIFY2(!run->isEnabled(), "no correspondence yet: nothing to transfer");
        QCOMPARE(page.jointBeingPlaced(), -1);
    }

    void cancelLeavesProjectUnchanged() {
        const auto before = m_win->document()->project().sourceCandidates->heads;
        const int undoCount = m_win->document()->undoStack()->count();
        QSignalSpy cancelled(m_win->worker(), &StageWorker::cancelled);
        QSignalSpy finished(m_win->worker(), &StageWorker::finished);
        commands::setCandidateParams(*m_win->document(), {30, true, 7});
        QVERIFY(m_win->runCandidates());
        m_win->worker()->cancel();
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(cancelled.count(), 1);
        QCOMPARE(finished.count(), 0);
        QCOMPARE(m_win->document()->project().sourceCandidates->heads, before);
        QCOMPARE(m_win->document()->undoStack()->count(), undoCount + 1);  // only the parameter change
        QVERIFY(m_win->document()->isStale(Stage::Candidates));
        m_win->document()->undoStack()->undo();  // back to the settings the candidates were computed with
        QVERIFY(!m_win->document()->isStale(Stage::Candidates));
    }

    void pairMarkersByClicking() {
        m_win->goToStep(2);
        VtkViewport* sv = m_win->sourceView();
        VtkViewport* tv = m_win->targetView();
        sv->renderNow();
        tv->renderNow();
        const std::vector<int> vs = visibleCandidates(sv);
        const std::vector<int> vt = visibleCandidates(tv);
        QVERIFY2(vs.size() >= 4 && vt.size() >= 4, "enough visible candidates in the front views");
        // Same frame and proportions: pair each visible target candidate with the nearest visible source one.
        m_clicked.clear();
        for (int i = 0; i < 4; ++i) {
            const int t = vt[i * vt.size() / 4];
            int s = vs.front();
            for (int c : vs)
                if ((sv->weldedPosition(c) - tv->weldedPosition(t)).norm() < (sv->weldedPosition(s) - tv->weldedPosition(t)).norm()) s = c;
            bool used = false;
            for (auto& pr : m_clicked) used = used || pr.first == s;
            if (used) continue;
            clickAt(sv, s);
            clickAt(tv, t);
            m_clicked.emplace_back(s, t);
        }
        QVERIFY(m_clicked.size() >= 3);
        const auto& pairs = m_win->document()->project().markers.pairs;
        QCOMPARE(pairs.size(), m_clicked.size());
        for (size_t i = 0; i < pairs.size(); ++i) {
            QCOMPARE(pairs[i].source, m_clicked[i].first);
            QCOMPARE(pairs[i].target, m_clicked[i].second);
        }
        QCOMPARE(m_win->markerModel()->rowCount(), static_cast<int>(pairs.size()));
        QVERIFY(m_win->nextBlockedReason().isEmpty());

        // Ctrl+click picks any vertex (the nearest vertex of the clicked triangle): target first this time.
        const int n = static_cast<int>(pairs.size());
        const QPoint ps = sv->projectedBounds().center();
        const QPoint pt = tv->projectedBounds().center();
        QTest::mouseClick(tv, Qt::LeftButton, Qt::ControlModifier, pt);
        QTest::mouseClick(sv, Qt::LeftButton, Qt::ControlModifier, ps);
        QCOMPARE(m_win->document()->project().markers.size(), n + 1);
        const auto& last = m_win->document()->project().markers.pairs.back();
        const QPoint back = sv->pixelOf(sv->weldedPosition(last.source));
        QVERIFY2((back - ps).manhattanLength() < 40, "picked vertex is under the cursor");

        // Clicking a paired marker selects its pair in the table.
        clickAt(sv, m_clicked[1].first);
        QCOMPARE(m_win->document()->selectedPair(), 1);
        QCOMPARE(m_win->markerTable()->currentIndex().row(), 1);

        // Alt+click moves the selected pair's target marker to another visible candidate (one undo step).
        int other = -1;
        for (int c : vt) {
            bool used = false;
            for (const auto& pr : m_win->document()->project().markers.pairs) used = used || pr.target == c;
            if (!used) { other = c; break; }
        }
        QVERIFY(other >= 0);
        clickAt(tv, other, Qt::AltModifier);
        QCOMPARE(m_win->document()->project().markers.pairs[1].target, other);
        QCOMPARE(m_win->document()->project().markers.size(), n + 1);
        m_win->document()->undoStack()->undo();
        QCOMPARE(m_win->document()->project().markers.pairs[1].target, m_clicked[1].second);
    }

    void undoRedoPairs() {
        QUndoStack* st = m_win->document()->undoStack();
        const int n = m_win->document()->project().markers.size();
        st->undo();
        QCOMPARE(m_win->document()->project().markers.size(), n - 1);
        st->undo();
        QCOMPARE(m_win->document()->project().markers.size(), n - 2);
        QCOMPARE(m_win->markerModel()->rowCount(), n - 2);
        st->redo();
        st->redo();
        QCOMPARE(m_win->document()->project().markers.size(), n);
        QCOMPARE(m_win->document()->project().markers.pairs[0].source, m_clicked[0].first);
        // Ctrl+Z through the Edit menu shortcut.
        QTest::keyClick(m_win.get(), Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(m_win->document()->project().markers.size(), n - 1);
        QTest::keyClick(m_win.get(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QCOMPARE(m_win->document()->project().markers.size(), n);
        // Removing the Ctrl+clicked pair for the rest of the run (an undoable delete).
        commands::removeMarkerPairs(*m_win->document(), {n - 1});
        QCOMPARE(m_win->document()->project().markers.size(), n - 1);
    }

    void tableEditGoesThroughUndo() {
        MarkerTableModel* m = m_win->markerModel();
        const int before = m_win->document()->project().markers.pairs[0].source;
        const int count = m_win->document()->undoStack()->count();
        QVERIFY(m->setData(m->index(0, MarkerTableModel::SourceVertex), before + 1, Qt::EditRole));
        QCOMPARE(m_win->document()->project().markers.pairs[0].source, before + 1);
        QCOMPARE(m_win->document()->undoStack()->count(), count + 1);
        QVERIFY(!m->setData(m->index(0, MarkerTableModel::SourceVertex), 1 << 28, Qt::EditRole));  // no such vertex
        m_win->document()->undoStack()->undo();
        QCOMPARE(m_win->document()->project().markers.pairs[0].source, before);
        // Reorder and back.
        const auto p0 = m_win->document()->project().markers.pairs[0].source;
        commands::reorderMarkerPair(*m_win->document(), 0, 2);
        QCOMPARE(m_win->document()->project().markers.pairs[2].source, p0);
        m_win->document()->undoStack()->undo();
        QCOMPARE(m_win->document()->project().markers.pairs[0].source, p0);
    }

    void correspondenceAndTransferInWorker() {
        m_win->goToStep(3);
        QVERIFY(!m_win->nextBlockedReason().isEmpty());
        QSignalSpy progress(m_win->worker(), &StageWorker::progress);
        QSignalSpy finished(m_win->worker(), &StageWorker::finished);
        QVERIFY(m_win->runCorrespondence());
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(finished.count(), 1);
        QVERIFY(progress.count() >= 1);
        const Project& p = m_win->document()->project();
        QVERIFY(p.hasCorrespondence());
        QCOMPARE(static_cast<int>(p.correspondence->targetToSource.size()), m_win->document()->target()->welded.mesh.vertexCount());
        QCOMPARE(p.markerResidual.size(), p.markers.pairs.size());
        QCOMPARE(p.correspondence->markerResidual, p.markerResidual);
        QVERIFY(m_win->nextBlockedReason().isEmpty());

        // Undo of a stage restores the previous (absent) result; redo brings it back. The undo steps share
        // the one result (no copy): redo restores the very object.
        const CorrespondenceResult* computed = p.correspondence.get();
        m_win->document()->undoStack()->undo();
        QVERIFY(!m_win->document()->project().hasCorrespondence());
        m_win->document()->undoStack()->redo();
        QVERIFY(m_win->document()->project().hasCorrespondence());
        QCOMPARE(m_win->document()->project().correspondence.get(), computed);

        m_win->goToStep(4);
        progress.clear();
        finished.clear();
        int ticks = 0;  // the event loop keeps turning while the stage runs
        QTimer ticker;
        connect(&ticker, &QTimer::timeout, [&] { ++ticks; });
        ticker.start(5);
        QVERIFY(m_win->runTransfer());
        QVERIFY(m_win->worker()->isRunning());
        QVERIFY(test::waitForStage(m_win->worker()));
        ticker.stop();
        QCOMPARE(finished.count(), 1);
        QVERIFY(progress.count() >= 1);
        QVERIFY(ticks > 0);
        const auto rig = m_win->document()->state().transferred;
        QVERIFY(rig);
        QCOMPARE(rig->skeleton.jointCount(), m_win->document()->source()->character.skeleton.jointCount());
        QCOMPARE(rig->vertexCount(), m_win->document()->target()->character.vertexCount());
        QCOMPARE(rig->animations.size(), m_win->document()->source()->character.animations.size());
        QVERIFY(m_win->nextBlockedReason().isEmpty());

        // Step 5's settings: a change marks the transfer stale, the next transfer uses it, undo restores it.
        auto* stiffness = m_win->findChild<QDoubleSpinBox*>("skinStiffness");
        QVERIFY(stiffness && m_win->findChild<QDoubleSpinBox*>("matchDistance") && m_win->findChild<QSpinBox*>("smoothing"));
        QCOMPARE(stiffness->value(), TransferSettings{}.skinStiffness);
        stiffness->setValue(0);  // one fit for skeleton and skin
        QCOMPARE(m_win->document()->project().transferSettings.skinStiffness, 0.0);
        QVERIFY(m_win->document()->isStale(Stage::Transfer));
        QVERIFY(m_win->runTransfer());
        QVERIFY(test::waitForStage(m_win->worker()));
        const auto oneFit = m_win->document()->state().transferred;
        QVERIFY(oneFit && oneFit != rig);
        double changed = 0;
        for (size_t m = 0; m < rig->meshes.size(); ++m)
            for (int v = 0; v < rig->meshes[m].vertexCount(); ++v) {
                const auto& a = rig->meshes[m].skin.weights[v];
                const auto& b = oneFit->meshes[m].skin.weights[v];
                changed += a.size() != b.size() || (!a.empty() && std::abs(a[0].weight - b[0].weight) > 1e-6);
            }
        QVERIFY2(changed > 10, "the weights come from the other fit");
        m_win->document()->undoStack()->undo();  // the transfer
        m_win->document()->undoStack()->undo();  // the setting
        QCOMPARE(stiffness->value(), TransferSettings{}.skinStiffness);
        QCOMPARE(m_win->document()->state().transferred, rig);
        QVERIFY(!m_win->document()->isStale(Stage::Transfer));
        auto* pull = m_win->findChild<QDoubleSpinBox*>("markerPull");
        QVERIFY(pull);
        QCOMPARE(pull->value(), TransferSettings{}.markerPull);
        pull->setValue(0);  // markers do not move joints
        QCOMPARE(m_win->document()->project().transferSettings.markerPull, 0.0);
        QVERIFY(m_win->document()->isStale(Stage::Transfer));
        m_win->document()->undoStack()->undo();
        QCOMPARE(pull->value(), TransferSettings{}.markerPull);
        QVERIFY(!m_win->document()->isStale(Stage::Transfer));

        // Placing a joint by hand: the rig changes at once (not stale), undo restores it, the next transfer
        // keeps the placement.
        auto* joint = m_win->findChild<QComboBox*>("placeJoint");
        auto* y = m_win->findChild<QDoubleSpinBox*>("jointPosy");
        QVERIFY(joint && y && joint->isEnabled());
        const int knee = rig->skeleton.find("leg_L");
        emit m_win->targetView()->bonePicked(knee);  // Shift+click on a bone picks the joint to place
        QCOMPARE(joint->currentText(), QString("leg_L"));
        QCOMPARE(m_win->targetView()->highlightedJoint(), knee);  // drawn as a larger sphere on step 5 ...
        QVERIFY(m_win->targetView()->isHighlightShown());
        m_win->goToStep(5);
        QVERIFY(!m_win->targetView()->isHighlightShown());  // ... and only there
        m_win->goToStep(4);
        QVERIFY(m_win->targetView()->isHighlightShown());
        const double kneeY = rig->skeleton.joints[knee].globalBind(1, 3);
        QCOMPARE(y->value(), std::round(kneeY * 1000) / 1000);
        y->setValue(kneeY - 0.1);
        y->setValue(kneeY - 0.15);  // a second edit of the same joint: one undo step
        auto placed = m_win->document()->state().transferred;
        QVERIFY(placed != rig);
        QVERIFY(std::abs(placed->skeleton.joints[knee].globalBind(1, 3) - (kneeY - 0.15)) < 1e-3);  // 3 decimals shown
        QCOMPARE(placed->skeleton.joints[knee].globalBind(0, 3), rig->skeleton.joints[knee].globalBind(0, 3));  // x untouched
        QVERIFY(!m_win->document()->isStale(Stage::Transfer));
        QCOMPARE(m_win->document()->project().jointPlacements.size(), size_t(1));
        m_win->document()->undoStack()->undo();
        QCOMPARE(m_win->document()->state().transferred, rig);
        QVERIFY(m_win->document()->project().jointPlacements.empty());
        QVERIFY(std::abs(y->value() - kneeY) < 1e-3);
        m_win->document()->undoStack()->redo();
        QVERIFY(m_win->runTransfer());
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(m_win->document()->state().transferred->skeleton.joints[knee].globalBind(1, 3), placed->skeleton.joints[knee].globalBind(1, 3));
        m_win->document()->undoStack()->undo();  // the transfer
        m_win->document()->undoStack()->undo();  // the placement
        QCOMPARE(m_win->document()->state().transferred, rig);

        // Ctrl+Shift+click in the target view: the joint goes inside the limb under the cursor (the middle of
        // the view ray's way through it), so it is drawn where it was clicked.
        VtkViewport* view = m_win->targetView();
        view->renderNow();
        const Eigen::Vector3d kneeAt = rig->skeleton.joints[knee].globalBind.block<3, 1>(0, 3);
        const QPoint click = view->pixelOf(kneeAt) + QPoint(0, 6);  // a little below the knee on screen
        QVERIFY(view->rect().contains(click));
        QTest::mouseClick(view, Qt::LeftButton, Qt::ControlModifier | Qt::ShiftModifier, click);
        const auto clicked = m_win->document()->state().transferred;
        QVERIFY(clicked != rig);
        const Eigen::Vector3d kneeNow = clicked->skeleton.joints[knee].globalBind.block<3, 1>(0, 3);
        QVERIFY((view->pixelOf(kneeNow) - click).manhattanLength() <= 2);
        QVERIFY((kneeNow - kneeAt).norm() < 0.25);  // inside the same leg, not on the far side of the body
        QVERIFY(kneeNow.y() < kneeAt.y());
        ClosestPointTree surface;  // inside: away from the surface (a first-hit pick would lie on it)
        surface.build(m_win->document()->target()->welded.mesh);
        const double toSurface = (surface.closest(kneeNow).position - kneeNow).norm();
        qInfo("clicked knee %.3f from the target surface", toSurface);
        QVERIFY(toSurface > 0.05);
        QCOMPARE(m_win->document()->project().jointPlacements.size(), size_t(1));
        // A click beside the body (no surface under it) places nothing; nor does one on another step.
        QTest::mouseClick(view, Qt::LeftButton, Qt::ControlModifier | Qt::ShiftModifier, QPoint(2, 2));
        QCOMPARE(m_win->document()->state().transferred, clicked);
        m_win->goToStep(5);
        QTest::mouseClick(view, Qt::LeftButton, Qt::ControlModifier | Qt::ShiftModifier, click);
        QCOMPARE(m_win->document()->state().transferred, clicked);
        m_win->goToStep(4);
        m_win->document()->undoStack()->undo();
        QCOMPARE(m_win->document()->state().transferred, rig);

        // Changing an earlier input marks the later results stale.
        CorrespondenceParams cp = p.correspondenceParams;
        cp.markerWeight *= 2;
        commands::setCorrespondenceParams(*m_win->document(), cp, p.correspondenceMethod);
        QVERIFY(m_win->document()->isStale(Stage::Correspondence));
        QVERIFY(m_win->document()->isStale(Stage::Transfer));
        m_win->goToStep(3);
        QVERIFY(m_win->nextBlockedReason().contains("recompute"));
        m_win->document()->undoStack()->undo();
        QVERIFY(!m_win->document()->isStale(Stage::Transfer));
    }

    void playClip() {
        m_win->goToStep(5);
        VtkViewport* sv = m_win->sourceView();
        VtkViewport* tv = m_win->targetView();
        const int v = m_clicked[0].first;
        const Eigen::Vector3d bindS = sv->weldedPosition(v);
        const Eigen::Vector3d bindT = tv->weldedPosition(m_clicked[0].second);
        const int walk = m_win->document()->source()->character.findAnimation("walk");
        QVERIFY(walk >= 0);
        m_win->setClip(walk);
        const double played = m_win->playedSeconds();
        m_win->setPlaying(true);
        QVERIFY(m_win->isPlaying());
        QTest::qWait(600);
        m_win->setPlaying(false);
        qInfo("played %.2f s of clip in 0.6 s", m_win->playedSeconds() - played);
        QVERIFY2(m_win->playedSeconds() - played > 0.3, "the clip advanced in real time while playing");
        m_win->setPlaybackTime(0.45);
        QVERIFY((sv->weldedPosition(v) - bindS).norm() > 1e-3 || (tv->weldedPosition(m_clicked[0].second) - bindT).norm() > 1e-3);
        // Both characters move (the target with its transferred rig).
        double movedT = 0;
        const Eigen::MatrixX3d& Vt = m_win->document()->target()->welded.mesh.V;
        for (int i = 0; i < Vt.rows(); ++i) movedT = std::max(movedT, (tv->weldedPosition(i) - Vt.row(i).transpose()).norm());
        QVERIFY2(movedT > 0.01, "the target is posed by the clip");
        m_win->setClip(-1);
        QVERIFY((sv->weldedPosition(v) - bindS).norm() < 1e-6);
    }

    void exportWritesRiggedTarget() {
        m_win->goToStep(6);
        const QString out = m_tmp.filePath("f_dress_rigged.glb");
        QSignalSpy finished(m_win->worker(), &StageWorker::finished);
        QVERIFY(m_win->exportResult(out));
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(finished.count(), 1);
        const Character back = loadCharacter(out.toStdString());
        QCOMPARE(back.skeleton.jointCount(), 46);
        QCOMPARE(back.animations.size(), m_win->document()->source()->character.animations.size());
        QCOMPARE(back.faceCount(), m_win->document()->target()->character.faceCount());
        QVERIFY(back.isRigged());
    }

    void dropFilesOnViewports() {
        MainWindow w;
        w.setQuietDialogs(true);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        auto drop = [](VtkViewport* v, const QString& file) {
            QMimeData mime;
            mime.setUrls({QUrl::fromLocalFile(file)});
            const QPointF p(v->width() / 2.0, v->height() / 2.0);
            QDragEnterEvent enter(p.toPoint(), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(v, &enter);
            QVERIFY(enter.isAccepted());
            QDropEvent dropEv(p, Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(v, &dropEv);
            QVERIFY(dropEv.isAccepted());
        };
        drop(w.sourceView(), sample("m_robe.gltf"));
        QVERIFY(test::waitForStage(w.worker()));
        drop(w.targetView(), sample("horse_celtic.obj"));
        QVERIFY(test::waitForStage(w.worker()));
        QVERIFY(w.document()->source() && w.document()->target());
        QVERIFY(QString::fromStdString(w.document()->source()->path).endsWith("m_robe.gltf"));
        QVERIFY(QString::fromStdString(w.document()->target()->path).endsWith("horse_celtic.obj"));
        QVERIFY(w.targetView()->hasSurface());
    }

    void saveAndReopen() {
        const QString path = m_tmp.filePath("walker.rtproj");
        QVERIFY(m_win->saveProjectAs(path));
        QVERIFY(!m_win->windowTitle().contains("*"));
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QByteArray json = f.readAll();
        QVERIFY(json.contains("\"version\": 1"));
        QVERIFY2(!json.contains("\"source\": \"/"), "input paths are stored relative to the project");

        MainWindow w2;
        w2.setQuietDialogs(true);
        w2.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w2));
        QVERIFY(w2.openProject(path));
        QVERIFY(test::waitUntilIdle(w2.worker()));
        const Project& a = m_win->document()->project();
        const Project& b = w2.document()->project();
        QCOMPARE(b.sourcePath, a.sourcePath);
        QCOMPARE(b.targetPath, a.targetPath);
        QCOMPARE(b.markers.size(), a.markers.size());
        for (int i = 0; i < a.markers.size(); ++i) {
            QCOMPARE(b.markers.pairs[i].source, a.markers.pairs[i].source);
            QCOMPARE(b.markers.pairs[i].target, a.markers.pairs[i].target);
        }
        QCOMPARE(b.candidateParams.count, a.candidateParams.count);
        QVERIFY(b.sourceCandidates && a.sourceCandidates);
        QCOMPARE(b.sourceCandidates->heads, a.sourceCandidates->heads);
        QCOMPARE(b.hasCorrespondence(), a.hasCorrespondence());
        QCOMPARE(b.correspondence->targetToSource.size(), a.correspondence->targetToSource.size());
        QCOMPARE(w2.sourceView()->candidates().size(), a.sourceCandidates->heads.size());
        QVERIFY(!w2.document()->isDirty());
        QCOMPARE(w2.currentStep(), m_win->currentStep());
    }

    void shiftClickOnBoneShowsItsWeights() {
        m_win->goToStep(5);
        m_win->setPlaybackTime(0.0);
        QTest::qWait(50);
        for (VtkViewport* view : {m_win->sourceView(), m_win->targetView()}) {
            const Eigen::MatrixX3d& J = view->skeletonJoints();
            const std::vector<int>& parents = view->skeletonParents();
            QVERIFY2(J.rows() > 10, "the skeleton overlay is shown in the preview");
            // The longest bone on screen, clicked at its middle.
            int bone = -1;
            double longest = 0;
            for (Eigen::Index j = 0; j < J.rows(); ++j) {
                if (parents[j] < 0) continue;
                const double len = QLineF(view->pixelOf(J.row(parents[j]).transpose()), view->pixelOf(J.row(j).transpose())).length();
                if (len > longest) longest = len, bone = int(j);
            }
            QVERIFY(bone >= 0 && longest > 20);
            const QPoint mid = (view->pixelOf(J.row(parents[bone]).transpose()) + view->pixelOf(J.row(bone).transpose())) / 2;
            m_win->setHeatJoint(-1);
            QTest::mouseClick(view, Qt::LeftButton, Qt::ShiftModifier, mid);
            QCOMPARE(m_win->heatJoint(), parents[bone]);
            // Far from every bone: nothing changes.
            QTest::mouseClick(view, Qt::LeftButton, Qt::ShiftModifier, QPoint(2, 2));
            QCOMPARE(m_win->heatJoint(), parents[bone]);
        }
        m_win->setHeatJoint(-1);
    }

    void jumpToCentresBothViews() {
        const MarkerSet& markers = m_win->document()->project().markers;
        QVERIFY(markers.size() >= 2);
        const int row = markers.size() - 1;
        m_win->jumpToPair(row);
        const Eigen::Vector3d s = m_win->sourceView()->weldedPosition(markers.pairs[row].source);
        const Eigen::Vector3d t = m_win->targetView()->weldedPosition(markers.pairs[row].target);
        QVERIFY((m_win->sourceView()->focalPoint() - s).norm() < 1e-9);
        QVERIFY((m_win->targetView()->focalPoint() - t).norm() < 1e-9);
        // The marker is drawn at the centre of the view now.
        QTest::qWait(50);
        const QPoint c = m_win->targetView()->pixelOf(t);
        QVERIFY2(std::abs(c.x() - m_win->targetView()->width() / 2) <= 2 && std::abs(c.y() - m_win->targetView()->height() / 2) <= 2,
                 qPrintable(QString("marker at %1,%2").arg(c.x()).arg(c.y())));
    }

    void dockLayoutIsRemembered() {
        QString dockName;
        {
            MainWindow w;
            w.setQuietDialogs(true);
            w.show();
            QVERIFY(QTest::qWaitForWindowExposed(&w));
            const auto docks = w.findChildren<QDockWidget*>();
            QVERIFY(docks.size() >= 4);
            QDockWidget* d = docks.front();
            dockName = d->objectName();
            QVERIFY(!dockName.isEmpty() && d->isVisible());
            d->hide();  // the user closes a panel ...
            QVERIFY(w.close());  // ... and quits
        }
        {
            MainWindow w;  // next start: the panel stays closed
            w.setQuietDialogs(true);
            w.show();
            QVERIFY(QTest::qWaitForWindowExposed(&w));
            QDockWidget* d = w.findChild<QDockWidget*>(dockName);
            QVERIFY(d);
            QVERIFY2(!d->isVisible(), qPrintable(dockName + " should have stayed closed"));
            w.resetLayout();  // View > Reset layout brings it back
            QVERIFY(d->isVisible());
            QVERIFY(w.close());
        }
    }

    void autosaveRecoversMarkersAndParameters() {
        // Unsaved edits: a changed parameter and one pair fewer, then the autosave a crash would leave.
        Document& doc = *m_win->document();
        CandidateParams cp = doc.project().candidateParams;
        cp.count += 3;
        cp.seed = 11;
        commands::setCandidateParams(doc, cp);
        QVERIFY(doc.project().markers.size() >= 2);
        commands::removeMarkerPairs(doc, {0});
        QVERIFY(doc.isDirty());
        QFile::remove(m_win->autosavePath());
        m_win->autosave();
        QVERIFY(QFileInfo::exists(m_win->autosavePath()));

        MainWindow w3;  // the next session, after the crash
        w3.setQuietDialogs(true);
        w3.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w3));
        QVERIFY(w3.recoverAutosave());
        QVERIFY(test::waitUntilIdle(w3.worker()));
        const Project& a = doc.project();
        const Project& b = w3.document()->project();
        QCOMPARE(b.candidateParams.count, a.candidateParams.count);
        QCOMPARE(b.candidateParams.seed, a.candidateParams.seed);
        QCOMPARE(b.correspondenceParams.solver, a.correspondenceParams.solver);
        QCOMPARE(b.markers.size(), a.markers.size());
        for (int i = 0; i < a.markers.size(); ++i) {
            QCOMPARE(b.markers.pairs[i].source, a.markers.pairs[i].source);
            QCOMPARE(b.markers.pairs[i].target, a.markers.pairs[i].target);
        }
        QVERIFY2(w3.document()->isDirty(), "recovered work is unsaved work");
        QCOMPARE(w3.document()->filePath(), doc.filePath());  // belongs to the original project
        QFile::remove(m_win->autosavePath());
    }

    void openProjectWithMissingInput() {
        Project p;
        p.sourcePath = m_tmp.filePath("moved_away.gltf").toStdString();
        p.targetPath = sample("f_dress.obj").toStdString();
        const QString path = m_tmp.filePath("missing.rtproj");
        saveProject(p, path.toStdString());
        MainWindow w;
        w.setQuietDialogs(true);  // with dialogs the window asks where the file is now
        QVERIFY(!w.openProject(path));
        QVERIFY2(w.lastError().contains("moved_away.gltf"), qPrintable(w.lastError()));
        QVERIFY(w.document()->source() == nullptr);

        // The user locates the moved file: the project opens with the new path.
        MainWindow w2;
        w2.setQuietDialogs(true);
        QString asked;
        w2.setFileLocator([&](const QString& missing, const QString&) {
            asked = missing;
            return sample("m_naked.gltf");
        });
        w2.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w2));
        QVERIFY(w2.openProject(path));
        QVERIFY(test::waitForStage(w2.worker()));
        QVERIFY(asked.endsWith("moved_away.gltf"));
        QVERIFY(w2.document()->source());
        QCOMPARE(QString::fromStdString(w2.document()->project().sourcePath), sample("m_naked.gltf"));
        QCOMPARE(w2.document()->source()->character.skeleton.jointCount(), 46);

        // Giving up (empty answer) leaves the window as it was.
        MainWindow w3;
        w3.setQuietDialogs(true);
        w3.setFileLocator([](const QString&, const QString&) { return QString(); });
        QVERIFY(!w3.openProject(path));
        QVERIFY(w3.document()->source() == nullptr);
    }

    /// Largest difference of joint positions and of skin weights between two rigs of the same target.
    static std::pair<double, double> rigDifference(const Character& a, const Character& b) {
        double joints = 0, weights = 0;
        if (a.skeleton.jointCount() != b.skeleton.jointCount() || a.meshes.size() != b.meshes.size()) return {1e9, 1e9};
        for (int j = 0; j < a.skeleton.jointCount(); ++j)
            joints = std::max(
                joints, (a.skeleton.joints[j].globalBind - b.skeleton.joints[j].globalBind).cwiseAbs().maxCoeff());
        for (size_t m = 0; m < a.meshes.size(); ++m)
            for (int v = 0; v < a.meshes[m].vertexCount(); ++v) {
                std::map<int, double> w;  // joint → weight difference (an influence only one has counts fully)
                for (const auto& i : a.meshes[m].skin.weights[v]) w[i.joint] += i.weight;
                for (const auto& i : b.meshes[m].skin.weights[v]) w[i.joint] -= i.weight;
                for (const auto& [joint, d] : w) weights = std::max(weights, std::abs(d));
            }
        return {joints, weights};
    }

    /// RMS distance of the source view's welded vertices from `reference` (same welded vertex order).
    static double viewDistance(VtkViewport* view, const TriMesh& reference) {
        double sum = 0;
        for (int v = 0; v < reference.vertexCount(); ++v)
            sum += (view->weldedPosition(v) - reference.V.row(v).transpose()).squaredNorm();
        return std::sqrt(sum / std::max(1, reference.vertexCount()));
    }

    void stepFourPosesTheSource() {
        // m_naked re-posed with its arms raised 45° (a known answer). Step 4 poses the source onto it first,
        // with the transfer's own parameters, so the correspondence it hands to step 5 is the one the
        // transfer would compute itself: the rig is the same as the transfer's alone.
        const Character naked = loadCharacter(sample("m_naked.gltf").toStdString());
        const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
        const Character raised = reposeCharacter(naked, {{"arm_L", z, 45}, {"arm_R", z, -45}});
        const QString file = m_tmp.filePath("arms_raised.glb");
        saveCharacter(test::staticCopy(raised), file.toStdString());
        QVERIFY(m_win->loadInputs(sample("m_naked.gltf"), file));
        QVERIFY(test::waitForStage(m_win->worker()));
        Document* doc = m_win->document();
        commands::setCorrespondenceParams(*doc, CorrespondenceParams{}, "fitted");
        commands::setTransferSettings(*doc, TransferSettings{});  // the pipeline's defaults (test_transfer)
        const TriMesh src = doc->source()->welded.mesh;
        const TriMesh tgt = doc->target()->welded.mesh;
        QCOMPARE(tgt.vertexCount(), src.vertexCount());
        const MarkerSet self = loadMarkers(RT_TEST_DATA_DIR "/markers/m_naked_to_m_naked.json", src, src);
        commands::setMarkers(*doc, moveMarkerTargets(self, tgt), "self markers, moved with the arms");
        m_win->goToStep(3);
        auto* log = m_win->findChild<QPlainTextEdit*>();
        QVERIFY(log);
        log->clear();
        QVERIFY(m_win->runCorrespondence());
        QVERIFY(test::waitForStage(m_win->worker(), 300000));
        QVERIFY(doc->project().hasCorrespondence());
        QVERIFY(doc->state().posedSource);

        // The log names the turns, largest first; both arms are found near their 45°.
        QString text = log->toPlainText();
        qInfo("%s", qPrintable(text));
        for (const char* arm : {"arm_L", "arm_R"}) {
            const auto m = QRegularExpression(QString("posed the source: .*%1 ([0-9.]+)°").arg(arm)).match(text);
            QVERIFY2(m.hasMatch(), qPrintable(text));
            QVERIFY2(std::abs(m.captured(1).toDouble() - 45) < 5, qPrintable(m.captured(0)));
        }
        // Step 4 shows the posed source: it stands like the target (the same vertices, arms raised); the
        // marker residuals are measured on it. Other steps show it as loaded.
        const double posedGap = viewDistance(m_win->sourceView(), tgt), loadedGap = [&] {
            double sum = 0;
            for (int v = 0; v < src.vertexCount(); ++v) sum += (src.V.row(v) - tgt.V.row(v)).squaredNorm();
            return std::sqrt(sum / src.vertexCount());
        }();
        qInfo("step 4's source view: RMS %.4f from the target (the loaded source %.4f)", posedGap, loadedGap);
        QVERIFY(posedGap < 0.2 * loadedGap);
        double worst = 0;
        for (double r : doc->project().markerResidual) worst = std::max(worst, r);
        qInfo("largest marker residual %.4f", worst);
        QVERIFY(worst < 0.02);
        m_win->goToStep(2);
        QVERIFY(viewDistance(m_win->sourceView(), src) < 1e-5);  // the views hold single precision

        // Step 5 with step 4's correspondence gives the rig the transfer computes on its own.
        m_win->goToStep(4);
        log->clear();
        QVERIFY(m_win->runTransfer());
        QVERIFY(test::waitForStage(m_win->worker(), 300000));
        const auto rig = doc->state().transferred;
        QVERIFY(rig);
        text = log->toPlainText();
        QVERIFY2(text.contains(QRegularExpression("posed the source: .*arm_L")),
                 qPrintable(text));  // the transfer's turns
        const TransferResult alone =
            transferRig(doc->source()->character, doc->target()->character, doc->project().markers);
        QVERIFY(alone.prefit.posed);
        const auto [joints, weights] = rigDifference(*rig, alone.character);
        qInfo("step 5 with step 4's correspondence vs the transfer alone: joints %.3g, weights %.3g", joints, weights);
        QVERIFY(joints < 1e-9);
        QVERIFY(weights < 1e-9);
        // (The correspondence on the unposed source, which step 4 handed over before, gives another rig.)
        TransferParams unposedGiven;
        unposedGiven.givenCorrespondence =
            computeCorrespondence(src, tgt, doc->project().markers, unposedGiven.fitting);
        const Character old =
            transferRig(doc->source()->character, doc->target()->character, doc->project().markers, unposedGiven)
                .character;
        qInfo("... with the unposed source's correspondence: weights differ by up to %.3g",
              rigDifference(old, alone.character).second);
        QVERIFY(rigDifference(old, alone.character).second > 1e-3);

        // The "pose fit" setting: on by default, undoable; turning it off makes step 4 and step 5 stale.
        auto* poseFit = m_win->findChild<QCheckBox*>("poseFit");
        QVERIFY(poseFit);
        QVERIFY(poseFit->isChecked());
        poseFit->setChecked(false);
        QCOMPARE(doc->project().transferSettings.poseFit, false);
        QVERIFY(doc->isStale(Stage::Transfer));
        QVERIFY(doc->isStale(Stage::Correspondence));  // it was computed on the posed source
        doc->undoStack()->undo();
        QVERIFY(poseFit->isChecked());
        QVERIFY(doc->project().transferSettings.poseFit);
        QVERIFY(!doc->isStale(Stage::Transfer));
        QVERIFY(!doc->isStale(Stage::Correspondence));
        doc->undoStack()->redo();
        QVERIFY(!poseFit->isChecked());
        // Off: step 4 works on the source as loaded, and so does the transfer.
        m_win->goToStep(3);
        log->clear();
        QVERIFY(m_win->runCorrespondence());
        QVERIFY(test::waitForStage(m_win->worker(), 300000));
        QVERIFY(!doc->state().posedSource);
        QVERIFY(log->toPlainText().contains("pose fit off"));
        QVERIFY(viewDistance(m_win->sourceView(), src) < 1e-5);
        m_win->goToStep(4);
        log->clear();
        QVERIFY(m_win->runTransfer());
        QVERIFY(test::waitForStage(m_win->worker(), 300000));
        QVERIFY(log->toPlainText().contains("pose fit off"));
        const auto unposed = doc->state().transferred;
        QVERIFY(unposed && unposed != rig);
        QVERIFY(rigDifference(*unposed, *rig).first > 1e-3);  // the arms' joints land elsewhere
    }

    void cleanupTestCase() { m_win.reset(); }
};

QTEST_MAIN(TestUi)
#include "test_ui.moc"
