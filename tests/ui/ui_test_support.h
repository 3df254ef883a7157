#pragma once
// Shared by the ui/render tests: GL format before QApplication, waiting for stages.
#include <QSignalSpy>
#include <QStandardPaths>
#include <QtTest>

#include "ui/viewports/gl_format.h"
#include "ui/workers/stage_worker.h"

namespace rt::test {

// QTEST_MAIN constructs the QApplication in main(); this runs before it.
inline const bool kGlFormatSet = [] {
    rt::ui::setDefaultSurfaceFormat();
    QStandardPaths::setTestModeEnabled(true);  // QSettings/autosave go to a test location
    return true;
}();

/// Shows `w` at 1400×900 and makes it the active window (shortcuts need it); false if that fails.
inline bool showActive(QWidget* w) {
    w->resize(1400, 900);
    w->show();
    if (!QTest::qWaitForWindowExposed(w)) return false;
    w->activateWindow();
    return QTest::qWaitForWindowActive(w);
}

/// Waits until the worker has ended (finished, failed or cancelled); returns false on timeout.
inline bool waitForStage(rt::ui::StageWorker* w, int timeoutMs = 120000) {
    QElapsedTimer t;
    t.start();
    while (w->isRunning() && t.elapsed() < timeoutMs) QTest::qWait(10);
    QTest::qWait(20);
    return !w->isRunning();
}

/// A MainWindow (template: no include here) with quiet dialogs, shown and active, `source` and `target`
/// loaded; false if any of it fails.
template <typename Window>
bool showAndLoad(Window* w, const QString& source, const QString& target) {
    w->setQuietDialogs(true);
    return showActive(w) && w->loadInputs(source, target) && waitForStage(w->worker());
}

/// Waits until the worker has ended and no stage follows within 100 ms (a reopened project on a step past
/// the correspondence runs the transfer again right after the load).
inline bool waitUntilIdle(rt::ui::StageWorker* w, int timeoutMs = 120000) {
    QElapsedTimer t;
    t.start();
    int idleMs = 0;
    while (idleMs < 100 && t.elapsed() < timeoutMs) {
        QTest::qWait(10);
        idleMs = w->isRunning() ? 0 : idleMs + 10;
    }
    return !w->isRunning();
}

/// A second MainWindow with quiet dialogs, shown, that opened the project `path` and is idle again (its
/// load and any stage it starts after it); false if any of it fails.
template <typename Window>
bool showAndOpen(Window* w, const QString& path) {
    w->setQuietDialogs(true);
    w->show();
    return QTest::qWaitForWindowExposed(w) && w->openProject(path) && waitUntilIdle(w->worker());
}

}  // namespace rt::test
