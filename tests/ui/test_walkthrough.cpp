// Issue 15: what a technical artist's walk-through of the desktop app found, one test per defect. Each
// drives the real window as the user did (clicks, keys, the table's editor) and checks what they saw.
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListView>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSpinBox>
#include <QStandardItemModel>
#include <QStatusBar>
#include <QTableView>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QtTest>
#include <Eigen/Geometry>

#include "core/io/character_io.h"
#include "core/mesh/skinning.h"
#include "tests/ui/ui_test_support.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/joint_colors.h"
#include "ui/main_window.h"
#include "ui/skinned_positions.h"
#include "ui/steps/timeline.h"
#include "ui/steps/weight_tools.h"
#include "ui/symmetric_markers.h"
#include "ui/models/marker_table_model.h"
#include "ui/viewports/vtk_viewport.h"

using namespace rt;
using namespace rt::ui;

class TestWalkthrough : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_win;
    QTemporaryDir m_tmp;

    static QString sample(const char* name) { return QString(RT_SAMPLES_DIR) + "/" + name; }
    static QString markerFile() { return QString(RT_TEST_DATA_DIR) + "/markers/m_naked_to_f_dress.json"; }
    Document* doc() const { return m_win->document(); }
    const MarkerSet& markers() const { return doc()->project().markers; }
    QString logText() const { return m_win->findChild<QPlainTextEdit*>()->toPlainText(); }

    /// A welded vertex of `view` that no marker uses, that a Ctrl+click at its own pixel picks and (if given)
    /// that `where` accepts.
    int freeVertex(VtkViewport* view, int side, int skip = 0, std::function<bool(const Eigen::Vector3d&)> where = {}) {
        view->renderNow();
        const int n = side == 0 ? doc()->source()->welded.mesh.vertexCount() : doc()->target()->welded.mesh.vertexCount();
        for (int v = 0; v < n; v += 7) {
            bool used = false;
            for (const auto& p : markers().pairs) used = used || (side == 0 ? p.source : p.target) == v;
            const QPoint px = view->pixelOf(view->weldedPosition(v));
            if (used || (where && !where(view->weldedPosition(v))) || !view->rect().contains(px) || view->pickAt(px, true) != v) continue;
            if (skip-- == 0) return v;
        }
        return -1;
    }

    void ctrlClick(VtkViewport* view, int vertex, Qt::KeyboardModifiers extra = Qt::NoModifier) {
        QTest::mouseClick(view, Qt::LeftButton, Qt::ControlModifier | extra, view->pixelOf(view->weldedPosition(vertex)));
    }

    std::vector<int> selectedRows() const {
        std::vector<int> rows;
        for (const auto& i : m_win->markerTable()->selectionModel()->selectedRows()) rows.push_back(i.row());
        std::sort(rows.begin(), rows.end());
        return rows;
    }

    /// Correspondence (the closest-point baseline: fast) and transfer on the current markers, once.
    void ensureTransfer() {
        if (doc()->state().transferred && !doc()->isStale(Stage::Transfer)) return;
        commands::setCorrespondenceParams(*doc(), doc()->project().correspondenceParams, "closest");
        m_win->goToStep(3);
        QVERIFY(m_win->runCorrespondence());
        QVERIFY(test::waitForStage(m_win->worker()));
        QVERIFY(doc()->project().hasCorrespondence());
        m_win->goToStep(4);
        QVERIFY(m_win->runTransfer());
        QVERIFY(test::waitForStage(m_win->worker(), 300000));
        QVERIFY(doc()->state().transferred);
    }

    /// Opens `project` in `w` (quiet) and waits until its transfer has run again.
    static bool openWithItsRig(MainWindow& w, const QString& project) {
        w.setQuietDialogs(true);
        w.show();
        if (!QTest::qWaitForWindowExposed(&w) || !w.openProject(project)) return false;
        QElapsedTimer t;
        t.start();
        while ((!w.document()->state().transferred || w.worker()->isRunning()) && t.elapsed() < 120000) QTest::qWait(20);
        return w.document()->state().transferred != nullptr;
    }

    static QTreeWidgetItem* topItem(QTreeWidget* tree, const QString& name) {
        for (int i = 0; i < tree->topLevelItemCount(); ++i)
            if (tree->topLevelItem(i)->text(0) == name) return tree->topLevelItem(i);
        return nullptr;
    }

private slots:
    void initTestCase() {
        QVERIFY(m_tmp.isValid());
        m_win = std::make_unique<MainWindow>();
        m_win->setQuietDialogs(true);
        QVERIFY(test::showActive(m_win.get()));
        QVERIFY(m_win->loadInputs(sample("m_naked.gltf"), sample("f_dress.obj")));
        QVERIFY(test::waitForStage(m_win->worker()));
        QVERIFY(m_win->importMarkers(markerFile()));
        QCOMPARE(markers().size(), 23);
        m_win->goToStep(2);
    }

    // 1. Row 1 selected, then a Ctrl+clicked pair: only the new pair is selected, Delete removes only it.
    void newPairReplacesTheSelection() {
        m_win->markerTable()->selectRow(0);
        QCOMPARE(selectedRows(), std::vector<int>{0});
        const int s = freeVertex(m_win->sourceView(), 0), t = freeVertex(m_win->targetView(), 1);
        QVERIFY(s >= 0 && t >= 0);
        ctrlClick(m_win->sourceView(), s);
        ctrlClick(m_win->targetView(), t);
        QCOMPARE(markers().size(), 24);
        QCOMPARE(doc()->selectedPair(), 23);
        QCOMPARE(selectedRows(), std::vector<int>{23});
        m_win->markerTable()->setFocus();
        QTest::keyClick(m_win->markerTable(), Qt::Key_Delete);
        QCOMPARE(markers().size(), 23);
        QCOMPARE(markers().pairs[0].name, std::string("head_top"));  // pair 1 is still there
        QCOMPARE(doc()->undoStack()->undoText(), QString("Remove marker pair 24"));
        doc()->undoStack()->undo();
        doc()->undoStack()->undo();  // the added pair
        QCOMPARE(markers().size(), 23);
    }

    // 2. Editing a vertex cell of row 3 with Enter keeps row 3 selected, and the editor closes cleanly.
    void tableEditKeepsTheRow() {
        QTest::failOnWarning(QRegularExpression("closeEditor|does not belong"));
        QTableView* table = m_win->markerTable();
        MarkerTableModel* model = m_win->markerModel();
        const QModelIndex cell = model->index(2, MarkerTableModel::SourceVertex);
        table->setFocus();
        table->setCurrentIndex(cell);
        QCOMPARE(doc()->selectedPair(), 2);
        table->edit(cell);
        auto* editor = table->viewport()->findChild<QSpinBox*>();
        QVERIFY(editor);
        const int before = markers().pairs[2].source;
        editor->setValue(before + 1);
        QTest::keyClick(editor, Qt::Key_Return);
        QTest::qWait(20);
        QCOMPARE(markers().pairs[2].source, before + 1);
        QCOMPARE(doc()->selectedPair(), 2);
        QCOMPARE(selectedRows(), std::vector<int>{2});
        QCOMPARE(table->currentIndex().row(), 2);
        doc()->undoStack()->undo();
        QCOMPARE(markers().pairs[2].source, before);
    }

    // 13. Colours: 23 pairs, 23 colours; deleting a pair keeps the colours of the others.
    void markerColoursAreStable() {
        MarkerTableModel* model = m_win->markerModel();
        auto colours = [&] {
            std::vector<QRgb> c;
            for (int r = 0; r < model->rowCount(); ++r)
                c.push_back(model->data(model->index(r, MarkerTableModel::Number), Qt::DecorationRole).value<QColor>().rgb());
            return c;
        };
        const std::vector<QRgb> before = colours();
        QCOMPARE(before.size(), size_t(23));
        for (size_t a = 0; a < before.size(); ++a)
            for (size_t b = a + 1; b < before.size(); ++b)
                QVERIFY2(before[a] != before[b], qPrintable(QString("pairs %1 and %2 share a colour").arg(a + 1).arg(b + 1)));
        commands::removeMarkerPairs(*doc(), {0});
        const std::vector<QRgb> after = colours();
        QCOMPARE(after.size(), size_t(22));
        for (size_t r = 0; r < after.size(); ++r) QCOMPARE(after[r], before[r + 1]);
        doc()->undoStack()->undo();
        QCOMPARE(colours(), before);
    }

    // 12. Moving a marker without Alt (window managers take Alt+drag): M toggles the move mode.
    void moveModeMovesTheSelectedMarker() {
        auto* action = m_win->findChild<QAction*>("moveMarkerMode");
        QVERIFY(action);
        QCOMPARE(action->shortcut(), QKeySequence("M"));
        QVERIFY2(m_win->shortcutsText().contains("move the selected pair's marker", Qt::CaseInsensitive),
                 qPrintable(m_win->shortcutsText()));
        m_win->jumpToPair(1);
        QCOMPARE(doc()->selectedPair(), 1);
        const int t = freeVertex(m_win->targetView(), 1);
        QVERIFY(t >= 0);
        QTest::keyClick(m_win.get(), Qt::Key_M);
        QVERIFY(action->isChecked());
        ctrlClick(m_win->targetView(), t);
        QCOMPARE(markers().size(), 23);
        QCOMPARE(markers().pairs[1].target, t);
        QTest::keyClick(m_win.get(), Qt::Key_M);
        QVERIFY(!action->isChecked());
        doc()->undoStack()->undo();
        QVERIFY(markers().pairs[1].target != t);
    }

    // 3. After deleting pair 1 the rows keep their own residuals.
    void residualsFollowTheirPairs() {
        ensureTransfer();
        MarkerTableModel* model = m_win->markerModel();
        const auto residual = [&](int row) { return model->data(model->index(row, MarkerTableModel::Residual), Qt::DisplayRole).toString(); };
        const QString second = residual(1), third = residual(2);
        QVERIFY(second != third);
        commands::removeMarkerPairs(*doc(), {0});
        QCOMPARE(residual(0), second);
        QCOMPARE(residual(1), third);
        doc()->undoStack()->undo();
        QCOMPARE(residual(1), second);
    }

    // 14. Placing markers (step 3) shows the bind pose, not the clip pose last previewed.
    void markerStepShowsTheBindPose() {
        ensureTransfer();
        m_win->goToStep(5);
        const int walk = doc()->source()->character.findAnimation("walk");
        QVERIFY(walk >= 0);
        m_win->setClip(walk);
        m_win->setPlaybackTime(0.45);
        const TriMesh& bindS = doc()->source()->welded.mesh;
        auto gap = [](VtkViewport* view, const TriMesh& bind) {
            double worst = 0;
            for (int v = 0; v < bind.vertexCount(); ++v)
                worst = std::max(worst, (view->weldedPosition(v) - bind.V.row(v).transpose()).norm());
            return worst;
        };
        QVERIFY(gap(m_win->sourceView(), bindS) > 1e-2);  // posed in the preview
        m_win->goToStep(2);
        QVERIFY(gap(m_win->sourceView(), bindS) < 1e-5);  // the views hold single precision
        QVERIFY(gap(m_win->targetView(), doc()->target()->welded.mesh) < 1e-5);
        m_win->goToStep(5);  // back in the preview: the clip's pose again
        QVERIFY(gap(m_win->sourceView(), bindS) > 1e-2);
        m_win->setClip(-1);
    }

    // 4. The residual heat map is step 4's: steps 5 and 6 show the joint weights; the menu says what is shown.
    void residualHeatStaysOnStepFour() {
        ensureTransfer();
        auto* residual = m_win->findChild<QCheckBox*>("residualHeat");
        auto* coloring = m_win->findChild<QComboBox*>("targetColoring");
        QVERIFY(residual && coloring);
        VtkViewport* tv = m_win->targetView();
        m_win->goToStep(3);
        residual->setChecked(true);
        QCOMPARE(tv->colorMode(), VtkViewport::ColorMode::Heat);
        QCOMPARE(tv->heatTitle(), QString("residual"));
        QCOMPARE(coloring->currentText(), QString("Heat map"));
        m_win->goToStep(5);
        const int spine = doc()->state().transferred->skeleton.find("spine1");
        m_win->setHeatJoint(spine);
        QCOMPARE(tv->colorMode(), VtkViewport::ColorMode::Heat);
        QCOMPARE(tv->heatTitle(), QString("spine1"));
        m_win->setHeatJoint(-1);
        QCOMPARE(tv->colorMode(), VtkViewport::ColorMode::Shaded);
        QCOMPARE(coloring->currentText(), QString("Shaded"));
        m_win->goToStep(3);  // still ticked: back on step 4 the residuals show again
        QCOMPARE(tv->heatTitle(), QString("residual"));
        QCOMPARE(coloring->currentText(), QString("Heat map"));
        residual->setChecked(false);
        QCOMPARE(coloring->currentText(), QString("Shaded"));
    }

    // 5. Export: the chosen format's extension is added, an empty path opens the dialog with a suggested
    // name, Ctrl+E works with the cursor in the path field.
    void exportPathsAndShortcut() {
        ensureTransfer();
        m_win->goToStep(6);
        auto* format = m_win->findChild<QComboBox*>("exportFormat");
        auto* path = m_win->findChild<QLineEdit*>("exportPath");
        QVERIFY(format && path);
        format->setCurrentText("glb");
        QVERIFY(m_win->exportResult(m_tmp.filePath("noext")));
        QVERIFY(test::waitForStage(m_win->worker()));
        QVERIFY2(QFileInfo::exists(m_tmp.filePath("noext.glb")), qPrintable(m_win->lastError()));

        QString suggested;
        m_win->setSaveFileChooser([&](const QString&, const QString& proposal, const QString&) {
            suggested = proposal;
            return m_tmp.filePath("chosen");
        });
        path->clear();
        QVERIFY(m_win->exportResult(QString()));
        QVERIFY(test::waitForStage(m_win->worker()));
        QVERIFY2(suggested.endsWith("f_dress_rigged.glb"), qPrintable(suggested));
        QVERIFY2(QFileInfo::exists(m_tmp.filePath("chosen.glb")), qPrintable(m_win->lastError()));
        QCOMPARE(path->text(), m_tmp.filePath("chosen.glb"));

        path->setText(m_tmp.filePath("ctrl_e.glb"));
        path->setFocus();
        QTest::keyClick(path, Qt::Key_E, Qt::ControlModifier);  // the button "animates" its click: 100 ms later
        QTRY_VERIFY_WITH_TIMEOUT(QFileInfo::exists(m_tmp.filePath("ctrl_e.glb")), 20000);
        QVERIFY(test::waitForStage(m_win->worker()));
        m_win->setSaveFileChooser(nullptr);
    }

    // 6. A reopened project on step 7 gets its rig again (the project keeps the correspondence, not the rig).
    void reopenedProjectCanExport() {
        ensureTransfer();
        m_win->goToStep(6);
        const QString file = m_tmp.filePath("walk.rtproj");
        QVERIFY(m_win->saveProjectAs(file));
        MainWindow w;
        QVERIFY(openWithItsRig(w, file));
        QCOMPARE(w.currentStep(), 6);
        QVERIFY(w.document()->state().transferred);
        QVERIFY(!w.document()->isStale(Stage::Transfer));
        QVERIFY(w.findChild<QPushButton*>("exportButton")->isEnabled());
        QVERIFY(!w.findChild<QLabel*>("nextReason")->text().contains("last step"));
        QVERIFY2(!w.document()->isDirty(), "recomputing what the project implies is no edit");
        QVERIFY(w.exportResult(m_tmp.filePath("reopened.glb")));
        QVERIFY(test::waitForStage(w.worker()));
        QVERIFY(QFileInfo::exists(m_tmp.filePath("reopened.glb")));
    }

    // 8. Nothing is cut at 1400×900: step 3's help, step 5's rows after a transfer, the Status column.
    void textFitsTheWindow() {
        ensureTransfer();
        auto* scroll = m_win->findChild<QScrollArea*>("pageScroll");
        QVERIFY(scroll);
        for (int step : {2, 4}) {
            m_win->goToStep(step);
            QTest::qWait(50);
            QVERIFY2(!scroll->horizontalScrollBar()->isVisible(),
                     qPrintable(QString("step %1 scrolls sideways: page needs %2, has %3").arg(step + 1)
                                    .arg(scroll->widget()->minimumSizeHint().width()).arg(scroll->viewport()->width())));
        }
        m_win->goToStep(2);
        auto* help = m_win->findChild<QLabel*>("pairHelp");
        QVERIFY(help && help->isVisible());
        QVERIFY(help->wordWrap());
        QVERIFY2(help->height() >= help->heightForWidth(help->width()), "all lines of the help are shown");
        // A duplicate pair gives the longest status text.
        MarkerPair dup = markers().pairs[10];
        commands::addMarkerPair(*doc(), dup);
        QTest::qWait(50);
        QTableView* table = m_win->markerTable();
        const int col = MarkerTableModel::Status;
        const QString status = m_win->markerModel()->data(m_win->markerModel()->index(23, col), Qt::DisplayRole).toString();
        QVERIFY(status.startsWith("duplicate"));
        const int needed = table->fontMetrics().horizontalAdvance(status);
        QVERIFY2(table->columnWidth(col) >= needed, qPrintable(QString("Status column %1 < %2").arg(table->columnWidth(col)).arg(needed)));
        QVERIFY2(table->columnViewportPosition(col) + needed <= table->viewport()->width(), "the Status column is in view");
        doc()->undoStack()->undo();
    }

    // 10. The Target panel describes the rigged target after the transfer.
    void targetPanelShowsTheRig() {
        ensureTransfer();
        auto* panel = m_win->findChild<QTreeWidget*>("targetPanel");
        QVERIFY(panel);
        QTreeWidgetItem* skeleton = topItem(panel, "Skeleton");
        QTreeWidgetItem* clips = topItem(panel, "Clips");
        QVERIFY(skeleton && clips);
        QCOMPARE(skeleton->text(1), QString("46 joints"));
        QCOMPARE(clips->text(1), QString::number(doc()->source()->character.animations.size()));
    }

    // 11. While the failure dialog is open, nothing says to wait for the stage; the progress bar is reset.
    void failureClearsTheProgress() {
        ensureTransfer();
        m_win->goToStep(6);
        QString reasonDuring, progressDuring;
        bool sawDialog = false;
        QTimer poll;
        connect(&poll, &QTimer::timeout, [&] {
            if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
                sawDialog = true;
                reasonDuring = m_win->findChild<QLabel*>("nextReason")->text();
                progressDuring = m_win->findChild<QProgressBar*>("progress")->text();
                box->done(QMessageBox::Ok);
            }
        });
        poll.start(20);
        m_win->setQuietDialogs(false);
        QVERIFY(m_win->exportResult("/nonexistent-folder/x/rig.glb"));
        QVERIFY(test::waitForStage(m_win->worker()));
        QTest::qWait(200);
        poll.stop();
        m_win->setQuietDialogs(true);
        QVERIFY(sawDialog);
        QVERIFY2(!reasonDuring.contains("Wait"), qPrintable(reasonDuring));
        QVERIFY2(progressDuring.isEmpty(), qPrintable(progressDuring));
        QVERIFY(m_win->findChild<QLabel*>("progressLabel")->text().contains("failed"));
    }

    // 7. Loading a target again keeps the markers that still fit by position; a moved target drops them, saying so.
    void reloadingATargetKeepsFittingMarkers() {
        const MarkerSet before = markers();
        QVERIFY(m_win->loadInput(1, sample("f_dress.obj")));
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(markers().size(), before.size());
        for (int i = 0; i < before.size(); ++i) QCOMPARE(markers().pairs[i].target, before.pairs[i].target);
        QVERIFY2(logText().contains("kept all 23 marker pairs"), qPrintable(logText().right(400)));
        // The same dress moved a metre aside: no marker fits; the log says so and undo brings them back.
        const QString moved = m_tmp.filePath("moved.obj");
        {
            QFile in(sample("f_dress.obj")), out(moved);
            QVERIFY(in.open(QIODevice::ReadOnly) && out.open(QIODevice::WriteOnly));
            for (const QByteArray& line : in.readAll().split('\n')) {
                const QList<QByteArray> f = line.split(' ');
                if (f.size() == 4 && f[0] == "v")
                    out.write("v " + QByteArray::number(f[1].toDouble() + 1.0) + " " + f[2] + " " + f[3] + "\n");
                else
                    out.write(line + "\n");
            }
        }
        QVERIFY(m_win->loadInput(1, moved));
        QVERIFY(test::waitForStage(m_win->worker()));
        QCOMPARE(markers().size(), 0);
        QVERIFY2(logText().contains("dropped 23 marker pairs"), qPrintable(logText().right(400)));
        doc()->undoStack()->undo();
        QCOMPARE(markers().size(), 23);
    }

    // 9. "Textured" is offered only when the file has a texture.
    void texturedOnlyWithATexture() {
        auto* coloring = m_win->findChild<QComboBox*>("targetColoring");
        auto* model = qobject_cast<QStandardItemModel*>(coloring->model());
        QVERIFY(model);
        QVERIFY(!m_win->targetView()->hasTexture());
        QVERIFY(!model->item(1)->isEnabled());
        // The dress with a texture of its own.
        const QString dir = m_tmp.filePath("textured");
        QDir().mkpath(dir);
        QImage img(8, 8, QImage::Format_RGB32);
        img.fill(Qt::red);
        QVERIFY(img.save(dir + "/dress.png"));
        {
            QFile mtl(dir + "/dress.mtl");
            QVERIFY(mtl.open(QIODevice::WriteOnly));
            mtl.write("newmtl dress\nKd 1 1 1\nmap_Kd dress.png\n");
            QFile in(sample("f_dress.obj")), out(dir + "/dress.obj");
            QVERIFY(in.open(QIODevice::ReadOnly) && out.open(QIODevice::WriteOnly));
            out.write("mtllib dress.mtl\nusemtl dress\n" + in.readAll());
        }
        QVERIFY(m_win->loadInput(1, dir + "/dress.obj"));
        QVERIFY(test::waitForStage(m_win->worker()));
        QVERIFY(m_win->targetView()->hasTexture());
        QVERIFY(model->item(1)->isEnabled());
        doc()->undoStack()->undo();
        QVERIFY(!model->item(1)->isEnabled());
    }

    // ---- what an artist expects (issue 15's second part) ----

    // Frame selected ("." as in Blender, View menu): both views on the selected pair, else the whole meshes.
    void frameSelectedFramesThePair() {
        m_win->activateWindow();  // shortcuts need the active window (another window was open before)
        QVERIFY(QTest::qWaitForWindowActive(m_win.get()));
        m_win->goToStep(2);
        m_win->setHeatJoint(-1);
        for (VtkViewport* v : {m_win->sourceView(), m_win->targetView()}) v->resetView();
        const double whole = m_win->targetView()->cameraDistance();
        m_win->jumpToPair(3);
        m_win->sourceView()->setFocus();  // as after a click in a view (a line edit would take the key)
        QTest::keyClick(m_win->sourceView(), Qt::Key_Period);
        const MarkerPair& p = markers().pairs[3];
        QVERIFY((m_win->sourceView()->focalPoint() - m_win->sourceView()->weldedPosition(p.source)).norm() < 1e-9);
        QVERIFY((m_win->targetView()->focalPoint() - m_win->targetView()->weldedPosition(p.target)).norm() < 1e-9);
        qInfo("camera distance: whole mesh %.3f, framed pair %.3f", whole, m_win->targetView()->cameraDistance());
        QVERIFY(m_win->targetView()->cameraDistance() < 0.3 * whole);
        // The pair is drawn at the centre of the view.
        QTest::qWait(50);
        const QPoint c = m_win->targetView()->pixelOf(m_win->targetView()->weldedPosition(p.target));
        QVERIFY((c - m_win->targetView()->rect().center()).manhattanLength() <= 3);
        // Nothing selected: the whole mesh, centred on its box.
        doc()->selectPair(-1);
        QTest::keyClick(m_win->sourceView(), Qt::Key_Period);
        const TriMesh& t = doc()->target()->welded.mesh;
        const Eigen::Vector3d centre = 0.5 * (t.V.colwise().minCoeff() + t.V.colwise().maxCoeff()).transpose();
        QVERIFY((m_win->targetView()->focalPoint() - centre).norm() < 1e-6);
        QVERIFY(m_win->targetView()->cameraDistance() > 0.5 * whole);
    }

    // Marker names from the marker file, shown and edited in the table (one undo step), kept in marker files.
    void markerNamesShowAndEdit() {
        MarkerTableModel* model = m_win->markerModel();
        const QModelIndex name = model->index(0, MarkerTableModel::Name);
        QCOMPARE(model->data(name, Qt::DisplayRole).toString(), QString("head_top"));
        QVERIFY(model->flags(name) & Qt::ItemIsEditable);
        QVERIFY(model->setData(name, "crown", Qt::EditRole));
        QCOMPARE(markers().pairs[0].name, std::string("crown"));
        QVERIFY(doc()->undoStack()->undoText().startsWith("Name marker pair 1"));
        QVERIFY(!doc()->isStale(Stage::Transfer));  // a label changes no result
        const QString file = m_tmp.filePath("named.json");
        QVERIFY(m_win->exportMarkers(file));
        QFile f(file);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QVERIFY(f.readAll().contains("\"crown\""));
        doc()->undoStack()->undo();
        QCOMPARE(model->data(name, Qt::DisplayRole).toString(), QString("head_top"));
    }

    // The status bar: the hint for what the user does now, and the last message.
    void statusBarShowsHintAndLastMessage() {
        m_win->goToStep(2);
        auto* hint = m_win->findChild<QLabel*>("statusHint");
        QVERIFY(hint);
        QVERIFY2(hint->text().contains("Ctrl+click"), qPrintable(hint->text()));
        m_win->jumpToPair(2);
        m_win->targetView()->setFocus();
        QTest::keyClick(m_win->targetView(), Qt::Key_M);
        QVERIFY2(hint->text().contains("Move mode: a click moves pair 3's marker"), qPrintable(hint->text()));
        QTest::keyClick(m_win->targetView(), Qt::Key_M);
        QVERIFY(!hint->text().contains("Move mode"));
        QVERIFY(m_win->exportMarkers(m_tmp.filePath("status.json")));
        QVERIFY2(m_win->statusBar()->currentMessage().startsWith("exported 23 marker pairs"),
                 qPrintable(m_win->statusBar()->currentMessage()));
    }

    // Colour views: dominant joint and all influences where there are weights; matched / inpainted after a transfer.
    void colourViewsAreOffered() {
        ensureTransfer();
        m_win->goToStep(5);
        auto* coloring = m_win->findChild<QComboBox*>("targetColoring");
        auto* items = qobject_cast<QStandardItemModel*>(coloring->model());
        QVERIFY(items);
        using Mode = VtkViewport::ColorMode;
        for (Mode m : {Mode::Joints, Mode::Influences, Mode::Trust}) QVERIFY(items->item(static_cast<int>(m))->isEnabled());
        coloring->setCurrentIndex(static_cast<int>(Mode::Joints));
        QCOMPARE(m_win->targetView()->shownColorMode(), Mode::Joints);
        coloring->setCurrentIndex(static_cast<int>(Mode::Trust));
        QCOMPARE(m_win->targetView()->shownColorMode(), Mode::Trust);
        coloring->setCurrentIndex(0);
        // The source has no transfer: no trust view there.
        auto* sourceItems = qobject_cast<QStandardItemModel*>(m_win->findChild<QComboBox*>("sourceColoring")->model());
        QVERIFY(sourceItems->item(static_cast<int>(Mode::Joints))->isEnabled());
        QVERIFY(!sourceItems->item(static_cast<int>(Mode::Trust))->isEnabled());
    }

    void jointColoursKnownAnswers() {
        // Two vertices: one all joint 2, one 3:1 between joints 0 and 1.
        const std::vector<std::vector<Influence>> w = {{{2, 1.0}}, {{0, 0.75}, {1, 0.25}}, {}};
        const auto dominant = dominantJointColors(w);
        QCOMPARE(dominant[0], jointColor(2));
        QCOMPARE(dominant[1], jointColor(0));
        QCOMPARE(dominant[2], QColor(190, 190, 190));
        const auto blended = blendedJointColors(w);
        QCOMPARE(blended[0].rgb(), jointColor(2).rgb());
        QVERIFY(std::abs(blended[1].redF() - (0.75 * jointColor(0).redF() + 0.25 * jointColor(1).redF())) < 0.01);
        for (int a = 0; a < 40; ++a)  // joints' colours differ
            for (int b = a + 1; b < 40; ++b) QVERIFY(jointColor(a) != jointColor(b));
        // Two separate triangles: the first has one matched vertex (its others were inpainted), the second none
        // (unreached).
        TriMesh m;
        m.V = Eigen::MatrixX3d::Random(6, 3);
        m.F.resize(2, 3);
        m.F << 0, 1, 2, 3, 4, 5;
        const auto trust = trustColors({1, 0, 0, 0, 0, 0}, m);
        QCOMPARE(trust[0], kMatchedColor);
        QCOMPARE(trust[1], kInpaintedColor);
        QCOMPARE(trust[2], kInpaintedColor);
        for (int v = 3; v < 6; ++v) QCOMPARE(trust[v], kUnreachedColor);
        QVERIFY(trustColors({1, 0}, m).empty());  // not this mesh's
    }

    // Playback skins on the CPU into the views' arrays: the same pose as poseCharacter; markers hidden while playing.
    void playbackSkinsLikePoseCharacter() {
        const Character& c = doc()->source()->character;
        const int walk = c.findAnimation("walk");
        SkinnedPositions skin;
        skin.build(c);
        QVERIFY(skin.isBuiltFor(c));
        QCOMPARE(skin.vertexCount(), c.vertexCount());
        std::vector<float> posed(3 * c.vertexCount());
        for (double t : {0.0, 0.45, 0.9}) {
            skin.pose(c, walk, t, posed.data());
            const auto reference = poseCharacter(c, walk, t);
            double worst = 0;
            int v = 0;
            for (const auto& mesh : reference)
                for (Eigen::Index i = 0; i < mesh.rows(); ++i, ++v)
                    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(posed[3 * v + k] - mesh(i, k)));
            QVERIFY2(worst < 1e-4, qPrintable(QString("t %1: %2").arg(t).arg(worst)));
        }
        ensureTransfer();
        m_win->goToStep(5);
        m_win->setClip(walk);
        m_win->setPlaying(true);
        QVERIFY(m_win->sourceView()->isPlaybackMode() && m_win->targetView()->isPlaybackMode());
        QTest::qWait(300);
        m_win->setPlaying(false);
        QVERIFY(!m_win->sourceView()->isPlaybackMode());
        // Paused: the views show the pose at the clip's time (the source's vertex 0 as poseCharacter puts it).
        const auto reference = poseCharacter(c, walk, m_win->playbackTime());
        const int w0 = doc()->source()->welded.weldedOf[0];
        QVERIFY((m_win->sourceView()->weldedPosition(w0) - reference[0].row(0).transpose()).norm() < 1e-4);
        m_win->setClip(-1);
    }

    // The timeline: time and frame readout, key ticks, frame and key steps, a loop range; prop joints filtered.
    void timelineStepsAndLoops() {
        ensureTransfer();
        m_win->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(m_win.get()));
        m_win->goToStep(5);
        const Character& c = doc()->source()->character;
        const int walk = c.findAnimation("walk");
        m_win->setClip(walk);
        auto* timeline = m_win->findChild<Timeline*>("timeline");
        auto* readout = m_win->findChild<QLabel*>("timeReadout");
        QVERIFY(timeline && readout);
        const Animation& clip = c.animations[walk];
        QCOMPARE(timeline->frameRate(), 30.0);  // 0 A.D.'s clips: a key every 33 ms
        QCOMPARE(timeline->frameCount(), static_cast<int>(std::lround(clip.duration * 30)) + 1);
        QVERIFY(timeline->keyTimes().size() >= 2);
        m_win->setPlaybackTime(0);
        m_win->sourceView()->setFocus();
        QTest::keyClick(m_win->sourceView(), Qt::Key_BracketRight);  // next frame
        QVERIFY(std::abs(m_win->playbackTime() - 1.0 / 30) < 1e-9);
        QVERIFY2(readout->text().contains("frame 1 /"), qPrintable(readout->text()));
        QTest::keyClick(m_win->sourceView(), Qt::Key_BracketLeft);
        QCOMPARE(m_win->playbackTime(), 0.0);
        QTest::keyClick(m_win->sourceView(), Qt::Key_BracketRight, Qt::ControlModifier);  // next key
        QCOMPARE(m_win->playbackTime(), timeline->keyTimes()[1]);
        // Loop 0.2–0.5 s (I, O): playback stays inside it.
        m_win->setPlaybackTime(0.2);
        QTest::keyClick(m_win->sourceView(), Qt::Key_I);
        m_win->setPlaybackTime(0.5);
        QTest::keyClick(m_win->sourceView(), Qt::Key_O);
        QCOMPARE(timeline->loopIn(), 0.2);
        QCOMPARE(timeline->loopOut(), 0.5);
        QVERIFY(readout->text().contains("loop 6–15"));
        double lo = 1e9, hi = -1;
        QTimer sample;
        connect(&sample, &QTimer::timeout, [&] { lo = std::min(lo, m_win->playbackTime()), hi = std::max(hi, m_win->playbackTime()); });
        m_win->setPlaying(true);
        sample.start(5);
        QTest::qWait(900);
        sample.stop();
        m_win->setPlaying(false);
        qInfo("played between %.3f and %.3f s", lo, hi);
        QVERIFY(lo >= 0.2 - 1e-9 && hi <= 0.5 + 1e-9);
        QVERIFY(hi - lo > 0.15);  // it did play (and wrapped: 0.9 s of clip in a 0.3 s loop)
        QTest::keyClick(m_win->sourceView(), Qt::Key_L, Qt::ShiftModifier);
        QVERIFY(!timeline->hasLoop());
        // Prop joints: those without weights leave the joint lists.
        std::vector<char> drives(c.skeleton.jointCount(), 0);
        for (const auto& m : c.meshes)
            for (const auto& list : m.skin.weights)
                for (const auto& inf : list) drives[inf.joint] = 1;
        const int props = static_cast<int>(std::count(drives.begin(), drives.end(), 0));
        QVERIFY(props > 0);
        auto* hide = m_win->findChild<QCheckBox*>("hidePropJoints");
        QVERIFY(hide);
        hide->setChecked(true);
        auto* panel = m_win->findChild<QTreeWidget*>("sourcePanel");
        int hiddenJoints = 0;
        std::function<void(QTreeWidgetItem*)> count = [&](QTreeWidgetItem* it) {
            if (it->data(0, Qt::UserRole + 1).toBool() && it->isHidden()) ++hiddenJoints;
            for (int i = 0; i < it->childCount(); ++i) count(it->child(i));
        };
        for (int i = 0; i < panel->topLevelItemCount(); ++i) count(panel->topLevelItem(i));
        qInfo("%d of %d joints drive no vertex; %d hidden in the tree", props, c.skeleton.jointCount(), hiddenJoints);
        QVERIFY(hiddenJoints > 0 && hiddenJoints <= props);
        hide->setChecked(false);
        hiddenJoints = 0;
        for (int i = 0; i < panel->topLevelItemCount(); ++i) count(panel->topLevelItem(i));
        QCOMPARE(hiddenJoints, 0);
        m_win->setClip(-1);
    }

    // Symmetric placement: a picked pair also places its mirror image on both characters, one undo step.
    void symmetricPlacementMirrorsThePair() {
        // Known answer: both samples are mirror images of themselves across x = 0.
        for (const TriMesh* m : {&doc()->source()->welded.mesh, &doc()->target()->welded.mesh}) {
            const MirrorPlane p = findMirrorPlane(*m);
            qInfo("plane normal (%.3f, %.3f, %.3f), offset %.4f, error %.4f", p.normal.x(), p.normal.y(), p.normal.z(), p.offset, p.error);
            QVERIFY(std::abs(p.normal.x()) > 0.99);
            QVERIFY(std::abs(p.offset) < 0.02);
            QVERIFY(p.error < 0.01);
        }
        // Turned 30° about the vertical and moved aside: the plane turns and moves with it (a principal axis).
        TriMesh turned = doc()->source()->welded.mesh;
        const Eigen::Matrix3d R = Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
        const Eigen::Vector3d shift(1.0, 0.2, -0.5);
        turned.V = ((turned.V * R.transpose()).rowwise() + shift.transpose()).eval();
        const MirrorPlane q = findMirrorPlane(turned);
        const Eigen::Vector3d expected = R * Eigen::Vector3d::UnitX();
        qInfo("turned: normal (%.3f, %.3f, %.3f), error %.4f", q.normal.x(), q.normal.y(), q.normal.z(), q.error);
        QVERIFY(std::abs(q.normal.dot(expected)) > 0.99);
        QVERIFY(std::abs(q.offset - q.normal.dot(shift)) < 0.02);
        QVERIFY(q.error < 0.01);
        m_win->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(m_win.get()));
        m_win->goToStep(2);
        for (VtkViewport* v : {m_win->sourceView(), m_win->targetView()}) v->resetView();
        auto* action = m_win->findChild<QAction*>("symmetricPlacement");
        QVERIFY(action);
        action->setChecked(true);
        auto leftSide = [](const Eigen::Vector3d& x) { return x.x() > 0.4; };
        const int s = freeVertex(m_win->sourceView(), 0, 0, leftSide), t = freeVertex(m_win->targetView(), 1, 0, leftSide);
        QVERIFY(s >= 0 && t >= 0);
        ctrlClick(m_win->sourceView(), s);
        ctrlClick(m_win->targetView(), t);
        QCOMPARE(markers().size(), 25);
        QCOMPARE(doc()->undoStack()->undoText(), QString("Add marker pairs 24 and 25 (mirror images)"));
        const MarkerPair& a = markers().pairs[23];
        const MarkerPair& b = markers().pairs[24];
        const double diag = boundingBoxDiagonal(doc()->source()->welded.mesh.V);
        const Eigen::Vector3d mirroredS(-a.sourcePosition.x(), a.sourcePosition.y(), a.sourcePosition.z());
        const Eigen::Vector3d mirroredT(-a.targetPosition.x(), a.targetPosition.y(), a.targetPosition.z());
        qInfo("mirror pair off the reflection by %.4f (source), %.4f (target)", (b.sourcePosition - mirroredS).norm(), (b.targetPosition - mirroredT).norm());
        QVERIFY((b.sourcePosition - mirroredS).norm() < 0.02 * diag);
        QVERIFY((b.targetPosition - mirroredT).norm() < 0.02 * diag);
        doc()->undoStack()->undo();
        QCOMPARE(markers().size(), 23);
        action->setChecked(false);
    }

    // Weight touch-up: smooth, a brush stroke and mirror, each one undo step; kept in the export and the project.
    void weightTouchupIsUndoableAndKept() {
        ensureTransfer();
        m_win->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(m_win.get()));
        m_win->goToStep(5);
        m_win->setClip(-1);
        const auto rig = doc()->state().transferred;
        const int spine = rig->skeleton.find("spine1");
        m_win->setHeatJoint(spine);
        const WeldedSurface& welded = doc()->target()->welded;
        auto spineAt = [&](const Character& c, const WeldedSurface& w, int v) {
            const auto W = weldedWeights(c, w);  // kept: a range over W[v] of a temporary would dangle
            double x = 0;
            for (const auto& i : W[v]) x += i.joint == spine ? i.weight : 0;
            return x;
        };
        QUndoStack* undo = doc()->undoStack();
        m_win->findChild<QPushButton*>("smoothWeights")->click();
        QCOMPARE(undo->undoText(), QString("Smooth weights (spine1)"));
        QVERIFY(doc()->state().transferred != rig && !doc()->state().weightEdits.empty());
        undo->undo();
        QCOMPARE(doc()->state().transferred, rig);
        QVERIFY(doc()->state().weightEdits.empty());
        // A stroke with the brush (add 0.3 of spine1 within 5 % of the diagonal) on a chest vertex, left side.
        VtkViewport* tv = m_win->targetView();
        tv->resetView();
        int v = -1;
        for (int skip = 0; skip < 200 && v < 0; ++skip) {
            const int c = freeVertex(tv, 1, skip, [](const Eigen::Vector3d& x) { return x.x() > 0.15 && x.y() > 2.3 && x.y() < 3.0; });
            if (c < 0) break;
            if (spineAt(*rig, welded, c) < 0.5) v = c;
        }
        QVERIFY(v >= 0);
        const double before = spineAt(*rig, welded, v);
        auto* tools = m_win->findChild<WeightTools*>("weightTools");
        QVERIFY(tools);
        tools->setBrush(WeightTools::Brush::Add, 0.05, 0.3);
        tv->setFocus();
        QTest::keyClick(tv, Qt::Key_B);  // a button's shortcut clicks it 100 ms later
        QTRY_VERIFY(tools->isPainting() && tv->isPaintMode());
        const int count = undo->index();
        const QPoint p = tv->pixelOf(tv->weldedPosition(v));
        QTest::mousePress(tv, Qt::LeftButton, Qt::NoModifier, p);
        QTest::mouseMove(tv, p + QPoint(2, 0));
        QTest::mouseRelease(tv, Qt::LeftButton, Qt::NoModifier, p + QPoint(2, 0));
        QCOMPARE(undo->index(), count + 1);  // the whole stroke: one step
        QCOMPARE(undo->undoText(), QString("Paint spine1 (add)"));
        const double painted = spineAt(*doc()->state().transferred, welded, v);
        qInfo("spine1 at vertex %d: %.3f before, %.3f painted", v, before, painted);
        QVERIFY(painted > before + 0.2);
        QTest::keyClick(tv, Qt::Key_B);
        QTRY_VERIFY(!tools->isPainting());
        // Mirror: the painted vertex's mirror image on the right side gets the same spine1 weight (on the plane).
        m_win->findChild<QPushButton*>("mirrorWeights")->click();
        QVERIFY(undo->undoText().startsWith("Mirror weights left to right"));
        const Eigen::Vector3d x = welded.mesh.V.row(v).transpose();
        int mirror = 0;
        for (int u = 0; u < welded.mesh.vertexCount(); ++u)
            if ((welded.mesh.V.row(u).transpose() - Eigen::Vector3d(-x.x(), x.y(), x.z())).norm() <
                (welded.mesh.V.row(mirror).transpose() - Eigen::Vector3d(-x.x(), x.y(), x.z())).norm())
                mirror = u;
        QVERIFY(std::abs(spineAt(*doc()->state().transferred, welded, mirror) - painted) < 1e-6);
        undo->undo();  // the mirror
        QCOMPARE(spineAt(*doc()->state().transferred, welded, v), painted);
        // The export carries the edit (up to the export's 4 influences, renormalised).
        const QString glb = m_tmp.filePath("painted.glb");
        QVERIFY(m_win->exportResult(glb));
        QVERIFY(test::waitForStage(m_win->worker()));
        const Character exported = loadCharacter(glb.toStdString());
        const WeldedSurface exportedWelded = weldSurface(exported);
        QCOMPARE(exportedWelded.mesh.vertexCount(), welded.mesh.vertexCount());
        int e = 0;  // the exported vertex at v's position
        for (int u = 0; u < exportedWelded.mesh.vertexCount(); ++u)
            if ((exportedWelded.mesh.V.row(u) - welded.mesh.V.row(v)).norm() < (exportedWelded.mesh.V.row(e) - welded.mesh.V.row(v)).norm()) e = u;
        qInfo("exported spine1 at the painted vertex: %.3f", spineAt(exported, exportedWelded, e));
        QVERIFY(std::abs(spineAt(exported, exportedWelded, e) - painted) < 0.05);
        // The project keeps it: a reopened project's transfer gets the edit again.
        const QString project = m_tmp.filePath("painted.rtproj");
        QVERIFY(m_win->saveProjectAs(project));
        QCOMPARE(loadProject(project.toStdString()).weightEdits.size(), doc()->state().weightEdits.size());  // in the project file
        MainWindow w;
        QVERIFY(openWithItsRig(w, project));
        QVERIFY(w.document()->state().transferred);
        QCOMPARE(w.document()->state().weightEdits.size(), doc()->state().weightEdits.size());
        QVERIFY(std::abs(spineAt(*w.document()->state().transferred, w.document()->target()->welded, v) - painted) < 1e-6);
        undo->setIndex(count);  // back to before the stroke (the export's path is a step too)
        QVERIFY(std::abs(spineAt(*doc()->state().transferred, welded, v) - before) < 1e-12);
        m_win->setHeatJoint(-1);
    }

    // A big mesh plays its stand-in, and the stand-in follows the pose (not the bind pose it was made from).
    void standInFollowsThePose() {
        TriMesh m = doc()->target()->welded.mesh;
        for (int i = 0; i < 3; ++i) m = subdivideMidpoint(m);  // 59k triangles: stand-ins are made
        ViewportSurface surface;
        surface.V = m.V;
        surface.F = m.F;
        VtkViewport view;
        view.setFixedSize(400, 300);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        view.setSurface(surface);
        QVERIFY(view.waitForLod());
        view.setPlaybackMode(true);
        QVERIFY(view.isLodActive());
        QVERIFY(view.displayedTriangleCount() < m.faceCount() / 2);
        // Where the figure is drawn: the mean column of the pixels that are not background.
        auto meanColumn = [&] {
            const QImage img = view.grabFramebuffer();
            const QColor bg = view.background();
            double sum = 0;
            long count = 0;
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x) {
                    const QColor c = img.pixelColor(x, y);
                    if (std::abs(c.red() - bg.red()) + std::abs(c.green() - bg.green()) + std::abs(c.blue() - bg.blue()) > 30)
                        sum += x, ++count;
                }
            return count > 100 ? sum / count : -1.0;
        };
        const double atBind = meanColumn();
        QVERIFY(atBind > 0);
        // A "pose": the whole figure 0.3 of its height to the right, written as playback writes it.
        float* p = view.positionBuffer();
        QVERIFY(p);
        const double shift = 0.3 * (m.V.col(1).maxCoeff() - m.V.col(1).minCoeff());
        for (int v = 0; v < m.vertexCount(); ++v) p[3 * v] += static_cast<float>(shift);
        view.positionsWritten();
        QVERIFY(view.isLodActive());  // still the stand-in
        const double posed = meanColumn();
        qInfo("figure's mean column: %.1f at bind, %.1f posed (stand-in of %d triangles)", atBind, posed, view.displayedTriangleCount());
        QVERIFY(posed > atBind + 20);
        view.setPlaybackMode(false);  // full detail, at the pose
        QVERIFY(!view.isLodActive());
        QVERIFY(std::abs(meanColumn() - posed) < 3);
    }

    void cleanupTestCase() { m_win.reset(); }
};

QTEST_MAIN(TestWalkthrough)
#include "test_walkthrough.moc"
