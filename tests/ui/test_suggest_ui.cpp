// Issue 18 in the app: step 3's "Suggest pairs" on the bundled samples (m_naked → f_dress). The suggestion
// runs in the worker (progress, cancel), its pairs appear in the marker table as suggested with their
// confidence, and accepting one, accepting all, moving and deleting a suggestion are each one undo step;
// the project file keeps the state, and a project written before suggestions still loads.
#include <QFile>
#include <QLabel>
#include <QPushButton>
#include <QTableView>
#include <QTemporaryDir>
#include <QtTest>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/suggest_markers.h"
#include "core/project/project.h"
#include "tests/ui/ui_test_support.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/models/marker_table_model.h"
#include "ui/steps/markers_page.h"
#include "ui/viewports/vtk_viewport.h"

using namespace rt;
using namespace rt::ui;

class TestSuggestUi : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_win;
    QTemporaryDir m_tmp;
    MarkerSuggestion m_expected;  // the core's own suggestion on the same inputs

    static QString sample(const char* name) { return QString(RT_SAMPLES_DIR) + "/" + name; }
    Document* doc() const { return m_win->document(); }
    const std::vector<MarkerPair>& pairs() const { return doc()->project().markers.pairs; }
    MarkersPage* page() const { return m_win->findChild<MarkersPage*>(); }
    int suggestedCount() const { return static_cast<int>(commands::suggestedRows(*doc()).size()); }
    QString status(int row) const {
        return m_win->markerModel()->data(m_win->markerModel()->index(row, MarkerTableModel::Status), Qt::DisplayRole).toString();
    }
    void selectRow(int row) {
        m_win->markerTable()->selectionModel()->setCurrentIndex(m_win->markerModel()->index(row, 0),
                                                                QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
    }

private slots:
    void initTestCase() {
        QVERIFY(m_tmp.isValid());
        m_win = std::make_unique<MainWindow>();
        QVERIFY(test::showAndLoad(m_win.get(), sample("m_naked.gltf"), sample("f_dress.obj")));
        QVERIFY(doc()->source() && doc()->target());
        m_win->goToStep(2);
        const LoadedCharacter& s = *doc()->source();
        m_expected = suggestMarkers(s.character.skeleton, s.welded.mesh, weldedWeights(s.character, s.welded),
                                    doc()->target()->welded.mesh);
        QVERIFY(m_expected.pairs.size() >= 20);
    }

    void cancelLeavesTheProjectUnchanged() {
        QVERIFY(page()->suggestButton()->isEnabled());
        QSignalSpy cancelled(m_win->worker(), &StageWorker::cancelled);
        QSignalSpy progress(m_win->worker(), &StageWorker::progress);
        const int undo = doc()->undoStack()->index();
        QTest::mouseClick(page()->suggestButton(), Qt::LeftButton);
        QVERIFY(m_win->worker()->isRunning());
        QCOMPARE(m_win->worker()->currentStage(), QString("Suggest pairs"));
        QVERIFY(!page()->suggestButton()->isEnabled());  // one stage at a time
        QTRY_VERIFY_WITH_TIMEOUT(progress.count() > 0, 20000);
        m_win->worker()->cancel();
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(cancelled.count(), 1);
        QCOMPARE(doc()->project().markers.size(), 0);
        QCOMPARE(doc()->undoStack()->index(), undo);
        QVERIFY(page()->suggestButton()->isEnabled());
    }

    void suggestionsAppearAsSuggested() {
        QSignalSpy finished(m_win->worker(), &StageWorker::finished);
        const int undo = doc()->undoStack()->index();
        QVERIFY(!page()->acceptAllButton()->isEnabled());
        QTest::mouseClick(page()->suggestButton(), Qt::LeftButton);
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(finished.count(), 1);
        QCOMPARE(doc()->undoStack()->index(), undo + 1);  // one step for all of them
        // The core's pairs, in its order, each marked as suggested with its confidence.
        QCOMPARE(pairs().size(), m_expected.pairs.size());
        for (size_t i = 0; i < pairs().size(); ++i) {
            const MarkerPair& p = pairs()[i];
            QCOMPARE(p.source, m_expected.pairs[i].pair.source);
            QCOMPARE(p.target, m_expected.pairs[i].pair.target);
            QCOMPARE(p.name, m_expected.pairs[i].pair.name);
            QVERIFY(p.suggested);
            QCOMPARE(p.confidence, m_expected.pairs[i].confidence);
            QVERIFY(p.confidence >= (m_expected.pairs[i].chainCover ? 0.05 : 0.5) && p.confidence <= 1.0);
            QCOMPARE(status(static_cast<int>(i)), QString("suggested %1").arg(p.confidence, 0, 'f', 2));
            QVERIFY(m_win->markerModel()->data(m_win->markerModel()->index(static_cast<int>(i), 0), Qt::FontRole).value<QFont>().italic());
        }
        QCOMPARE(m_win->markerModel()->rowCount(), static_cast<int>(pairs().size()));
        QVERIFY(page()->acceptAllButton()->isEnabled());
        QVERIFY(m_win->findChild<QLabel*>("pairSummary")->text().contains(QString("%1 suggested").arg(pairs().size())));
        // The characters stand alike (same frame, human proportions): in bounding-box coordinates most pairs
        // join the same spot (a left/right or hand/foot mix-up lies half a body away).
        const auto normalised = [](const TriMesh& m, const Eigen::Vector3d& x) {
            const Eigen::Vector3d lo = m.V.colwise().minCoeff().transpose(), hi = m.V.colwise().maxCoeff().transpose();
            return Eigen::Vector3d((x - lo).cwiseQuotient(hi - lo));
        };
        int near = 0;
        for (const MarkerPair& p : pairs())
            near += (normalised(doc()->source()->welded.mesh, p.sourcePosition) - normalised(doc()->target()->welded.mesh, p.targetPosition)).norm() < 0.1;
        qInfo("%d of %zu pairs within 0.1 of the same spot (bounding-box units)", near, pairs().size());
        QVERIFY(near >= 0.9 * pairs().size());
        // The viewports show one marker per pair.
        QVERIFY(m_win->nextBlockedReason().isEmpty());  // the stages use suggested pairs as they are
        doc()->undoStack()->undo();
        QCOMPARE(doc()->project().markers.size(), 0);
        doc()->undoStack()->redo();
        QCOMPARE(pairs().size(), m_expected.pairs.size());
    }

    void acceptOneIsOneUndoStep() {
        selectRow(2);
        const int undo = doc()->undoStack()->index();
        QTest::mouseClick(page()->acceptButton(), Qt::LeftButton);
        QCOMPARE(doc()->undoStack()->index(), undo + 1);
        QVERIFY(!pairs()[2].suggested);
        QCOMPARE(pairs()[2].confidence, m_expected.pairs[2].confidence);  // the confidence stays
        QVERIFY(status(2) != status(1));
        QVERIFY(!status(2).startsWith("suggested"));
        QCOMPARE(suggestedCount(), static_cast<int>(m_expected.pairs.size()) - 1);
        QVERIFY(!doc()->isStale(Stage::Markers));
        doc()->undoStack()->undo();
        QVERIFY(pairs()[2].suggested);
        doc()->undoStack()->redo();
        QVERIFY(!pairs()[2].suggested);
    }

    void moveMakesItTheUsersPair() {
        // Alt+click moves the selected pair's target marker (as for any pair; Ctrl: any vertex, no candidates
        // here): the pair is the user's now.
        selectRow(0);
        VtkViewport* tv = m_win->targetView();
        tv->renderNow();
        const QPoint px = tv->projectedBounds().center();
        const int other = tv->pickAt(px, true);
        QVERIFY(other >= 0 && other != pairs()[0].target);
        const int undo = doc()->undoStack()->index();
        QTest::mouseClick(tv, Qt::LeftButton, Qt::AltModifier | Qt::ControlModifier, px);
        QCOMPARE(pairs()[0].target, other);
        QCOMPARE(doc()->undoStack()->index(), undo + 1);
        QVERIFY(!pairs()[0].suggested);
        QCOMPARE(pairs()[0].confidence, -1.0);
        doc()->undoStack()->undo();
        QCOMPARE(pairs()[0].target, m_expected.pairs[0].pair.target);
        QVERIFY(pairs()[0].suggested);
        QCOMPARE(pairs()[0].confidence, m_expected.pairs[0].confidence);
    }

    void deleteIsOneUndoStep() {
        const int n = doc()->project().markers.size();
        const int undo = doc()->undoStack()->index();
        commands::removeMarkerPairs(*doc(), {1});
        QCOMPARE(doc()->project().markers.size(), n - 1);
        QCOMPARE(doc()->undoStack()->index(), undo + 1);
        doc()->undoStack()->undo();
        QCOMPARE(doc()->project().markers.size(), n);
        QCOMPARE(pairs()[1].source, m_expected.pairs[1].pair.source);
        QVERIFY(pairs()[1].suggested);
    }

    void suggestingAgainKeepsAcceptedPairs() {
        // Pair 3 is accepted: a second suggestion replaces only the open ones and leaves its vertices alone.
        QVERIFY(!pairs()[2].suggested);
        const MarkerPair accepted = pairs()[2];
        commands::removeMarkerPairs(*doc(), {0, 1});  // two open suggestions gone...
        QVERIFY(m_win->suggestPairs());
        QVERIFY(test::waitForStage(m_win->worker()));
        int acceptedRows = 0, suggested = 0;
        for (const MarkerPair& p : pairs()) {
            if (!p.suggested) {
                ++acceptedRows;
                QCOMPARE(p.source, accepted.source);
                QCOMPARE(p.target, accepted.target);
            } else {
                ++suggested;
                QVERIFY(p.source != accepted.source && p.target != accepted.target);
            }
        }
        QCOMPARE(acceptedRows, 1);
        QCOMPARE(suggested, static_cast<int>(m_expected.pairs.size()) - 1);  // ...are back, pair 3 not twice
    }

    void acceptAllIsOneUndoStep() {
        const int undo = doc()->undoStack()->index();
        const int open = suggestedCount();
        QVERIFY(open > 10);
        QTest::mouseClick(page()->acceptAllButton(), Qt::LeftButton);
        QCOMPARE(doc()->undoStack()->index(), undo + 1);
        QCOMPARE(suggestedCount(), 0);
        QVERIFY(!page()->acceptAllButton()->isEnabled());
        doc()->undoStack()->undo();
        QCOMPARE(suggestedCount(), open);
        doc()->undoStack()->redo();
        QCOMPARE(suggestedCount(), 0);
        doc()->undoStack()->undo();  // open ones again, for the project file
    }

    void projectFileKeepsSuggestions() {
        const QString path = m_tmp.filePath("suggested.rtproj");
        QVERIFY(m_win->saveProjectAs(path));
        const Project back = loadProject(path.toStdString());
        QCOMPARE(back.markers.size(), doc()->project().markers.size());
        int open = 0;
        for (int i = 0; i < back.markers.size(); ++i) {
            const MarkerPair &a = pairs()[i], &b = back.markers.pairs[i];
            QCOMPARE(b.source, a.source);
            QCOMPARE(b.suggested, a.suggested);
            QCOMPARE(b.confidence, a.confidence);
            QCOMPARE(b.name, a.name);
            open += b.suggested;
        }
        QCOMPARE(open, suggestedCount());
        QVERIFY(open > 0 && open < back.markers.size());
        MainWindow w2;
        QVERIFY(test::showAndOpen(&w2, path));
        QCOMPARE(static_cast<int>(commands::suggestedRows(*w2.document()).size()), open);
        QVERIFY(w2.findChild<MarkersPage*>()->acceptAllButton()->isEnabled());
    }

    void projectWithoutSuggestionsStillLoads() {
        // A project written before issue 18 (tests/data/projects/before_suggestions.rtproj): no "name",
        // "suggested" or "confidence" on its markers.
        const Project p = loadProject(QString(RT_SOURCE_DIR "/tests/data/projects/before_suggestions.rtproj").toStdString());
        QCOMPARE(p.markers.size(), 2);
        for (const MarkerPair& m : p.markers.pairs) {
            QVERIFY(!m.suggested);
            QCOMPARE(m.confidence, -1.0);
            QVERIFY(m.name.empty());
        }
        QCOMPARE(p.markers.pairs[1].target, 17);
        // A confidence outside 0..1 is bad input naming the file.
        QFile f(m_tmp.filePath("bad_confidence.rtproj"));
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(R"({"format":"rigtransfer-project","version":1,"markers":[{"source":1,"target":2,"confidence":7}]})");
        f.close();
        try {
            loadProject(f.fileName().toStdString());
            QFAIL("a confidence of 7 was accepted");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("bad_confidence.rtproj") && QString(e.what()).contains("confidence"), e.what());
        }
    }

    void cleanupTestCase() { m_win.reset(); }
};

QTEST_MAIN(TestSuggestUi)
#include "test_suggest_ui.moc"
