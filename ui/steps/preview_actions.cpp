// MainWindow's preview (step 6) actions: the Play menu with frame and key steps and the loop range, and
// the prop-joint filter. In a file of their own so that main_window.cpp does not grow.
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QListView>
#include <QMenuBar>
#include <QPushButton>

#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/panels/character_panel.h"
#include "ui/steps/timeline.h"

namespace rt::ui {

void MainWindow::stepTo(double seconds) {
    if (m_step != 5 || m_clipIndex < 0) return;
    setPlaying(false);
    setPlaybackTime(seconds);
}

void MainWindow::buildPlayMenu() {
    QMenu* play = menuBar()->addMenu(tr("&Play"));
    play->setObjectName("playMenu");
    auto add = [&](const QString& text, const QKeySequence& key, const QString& name, auto fn) {
        QAction* a = play->addAction(text, this, fn);
        a->setShortcut(key);
        a->setObjectName(name);
        return a;
    };
    add(tr("Previous frame"), QKeySequence("["), "previousFrame", [this] { stepTo(m_timeline->steppedFrames(-1)); });
    add(tr("Next frame"), QKeySequence("]"), "nextFrame", [this] { stepTo(m_timeline->steppedFrames(1)); });
    add(tr("Previous key"), QKeySequence("Ctrl+["), "previousKey", [this] { stepTo(m_timeline->nextKey(-1)); });
    add(tr("Next key"), QKeySequence("Ctrl+]"), "nextKey", [this] { stepTo(m_timeline->nextKey(1)); });
    add(tr("First frame of the loop"), QKeySequence("Home"), "loopStart", [this] { stepTo(m_timeline->loopIn()); });
    play->addSeparator();
    add(tr("Loop starts here"), QKeySequence("I"), "loopIn", [this] {
        if (m_step == 5 && m_clipIndex >= 0) m_timeline->setLoop(m_time, m_timeline->loopOut());
    });
    add(tr("Loop ends here"), QKeySequence("O"), "loopOut", [this] {
        if (m_step == 5 && m_clipIndex >= 0) m_timeline->setLoop(m_timeline->loopIn(), m_time);
    });
    add(tr("Loop the whole clip"), QKeySequence("Shift+L"), "clearLoop", [this] { m_timeline->clearLoop(); });
}

void MainWindow::refreshPropJoints() {
    const bool hide = m_hidePropJoints && m_hidePropJoints->isChecked();
    m_sourcePanel->setPropJointsHidden(hide);
    m_targetPanel->setPropJointsHidden(hide);
    auto* list = qobject_cast<QListView*>(m_heatJoint->view());
    const LoadedCharacter* s = m_doc->source();
    if (!list || !s) return;
    std::vector<char> drives(s->character.skeleton.jointCount(), 0);
    for (const Mesh& m : s->character.meshes)
        for (const auto& weights : m.skin.weights)
            for (const Influence& inf : weights)
                if (inf.joint >= 0 && inf.joint < static_cast<int>(drives.size()) && inf.weight > 0) drives[inf.joint] = 1;
    for (int j = 0; j < static_cast<int>(drives.size()) && j + 1 < m_heatJoint->count(); ++j)
        list->setRowHidden(j + 1, hide && !drives[j]);  // row 0: "(none)"
}

}  // namespace rt::ui
