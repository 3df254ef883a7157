// MainWindow's preview (step 6): its page's choices wired up, the pose the views show (clip, time, skinning into the views),
// the heat maps and skeleton overlays, the Play menu with frame and key steps and the loop range, and the
// prop-joint filter. Out of main_window.cpp, which stays the window's frame.
#include <QAction>
#include <QTimer>
#include <QMenuBar>

#include "core/mesh/skinning.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/panels/character_panel.h"
#include "ui/skinned_positions.h"
#include "ui/steps/preview_page.h"
#include "ui/steps/timeline.h"
#include "ui/steps/weight_tools.h"
#include "ui/viewports/vtk_viewport.h"

namespace rt::ui {

namespace {

Eigen::MatrixX3d jointPositions(const Skeleton& sk, const Matrix4dList& global) {
    Eigen::MatrixX3d J(sk.jointCount(), 3);
    for (int j = 0; j < sk.jointCount(); ++j) J.row(j) = global[j].block<3, 1>(0, 3).transpose();
    return J;
}

std::vector<int> parentsOf(const Skeleton& sk) {
    std::vector<int> p;
    for (const auto& j : sk.joints) p.push_back(j.parent);
    return p;
}

}  // namespace

void MainWindow::connectPreviewPage() {
    m_timeline = m_previewPage->timeline();
    m_weightTools = m_previewPage->weightTools();
    connect(m_previewPage, &PreviewPage::clipChosen, this, &MainWindow::setClip);
    connect(m_previewPage, &PreviewPage::playToggled, this, &MainWindow::setPlaying);
    // Scrubbing plays like playback (stand-ins, markers hidden); full detail on release.
    connect(m_timeline, &Timeline::scrubStarted, this, [this] {
        for (VtkViewport* v : {m_sourceView, m_targetView}) v->setPlaybackMode(true);
    });
    connect(m_timeline, &Timeline::scrubFinished, this, [this] {
        if (!isPlaying())
            for (VtkViewport* v : {m_sourceView, m_targetView}) v->setPlaybackMode(false);
    });
    connect(m_timeline, &Timeline::scrubbed, this, &MainWindow::setPlaybackTime);
    connect(m_previewPage, &PreviewPage::heatJointChosen, this, &MainWindow::setHeatJoint);
    connect(m_previewPage, &PreviewPage::propJointsHiddenChanged, this, &MainWindow::refreshPropJoints);
    connect(m_weightTools, &WeightTools::message, this, &MainWindow::log);
}

void MainWindow::refreshSkeletons() {
    const LoadedCharacter* s = m_doc->source();
    if (s && !s->character.skeleton.isEmpty()) {
        const Skeleton& sk = shownSource().skeleton;
        const int shown = shownClip();
        const Matrix4dList g = shown >= 0 ? globalPose(sk, sampleLocalPose(sk, s->character.animations[shown], m_time))
                                          : globalPose(sk, bindLocalPose(sk));
        m_sourceView->setSkeleton(jointPositions(sk, g), parentsOf(sk));
    } else {
        m_sourceView->setSkeleton({}, {});
    }
    const auto& tr = m_doc->state().transferred;
    if (tr && !tr->skeleton.isEmpty()) {
        const Skeleton& sk = tr->skeleton;
        const int clip = s && shownClip() >= 0 ? tr->findAnimation(s->character.animations[shownClip()].name) : -1;
        const Matrix4dList g = clip >= 0 ? globalPose(sk, sampleLocalPose(sk, tr->animations[clip], m_time)) : globalPose(sk, bindLocalPose(sk));
        m_targetView->setSkeleton(jointPositions(sk, g), parentsOf(sk));
    } else {
        m_targetView->setSkeleton({}, {});
    }
}

void MainWindow::refreshHeat() {
    const LoadedCharacter* s = m_doc->source();
    const LoadedCharacter* t = m_doc->target();
    const Project& p = m_doc->project();
    // Target: residual heat map (after correspondence) or the transferred weights of the chosen joint.
    auto jointHeat = [](const Character& c, const WeldedSurface& w, int joint) {
        std::vector<double> h(w.mesh.vertexCount(), 0.0);
        const auto weights = weldedWeights(c, w);
        for (size_t v = 0; v < weights.size() && v < h.size(); ++v)
            for (const auto& inf : weights[v])
                if (inf.joint == joint) h[v] = inf.weight;
        return h;
    };
    if (s && m_heatJointIndex >= 0 && m_heatJointIndex < s->character.skeleton.jointCount()) {
        const QString name = QString::fromStdString(s->character.skeleton.joints[m_heatJointIndex].name);
        m_sourceView->setHeatField(jointHeat(s->character, s->welded, m_heatJointIndex), 0, 1, name);
        m_sourceView->setColorMode(VtkViewport::ColorMode::Heat);
    } else {
        m_sourceView->setHeatField({}, 0, 1, {});
    }
    const auto& rig = m_doc->state().transferred;
    if (t && m_residual && m_step == 3 && p.correspondence && static_cast<int>(p.correspondence->targetResidual.size()) == t->welded.mesh.vertexCount()) {
        const auto& r = p.correspondence->targetResidual;
        double hi = 0;
        for (double x : r) hi = std::max(hi, x);
        m_targetView->setHeatField(r, 0, hi > 0 ? hi : 1, tr("residual"));
        m_targetView->setColorMode(VtkViewport::ColorMode::Heat);
    } else if (t && rig && m_heatJointIndex >= 0 && m_heatJointIndex < rig->skeleton.jointCount() &&
               rig->vertexCount() == t->character.vertexCount()) {
        m_targetView->setHeatField(jointHeat(*rig, t->welded, m_heatJointIndex), 0, 1,
                                   QString::fromStdString(rig->skeleton.joints[m_heatJointIndex].name));
        m_targetView->setColorMode(VtkViewport::ColorMode::Heat);
    } else {
        m_targetView->setHeatField({}, 0, 1, {});
    }
}

void MainWindow::setClip(int clip) {
    const LoadedCharacter* s = m_doc->source();
    m_clipIndex = (s && clip >= 0 && clip < static_cast<int>(s->character.animations.size())) ? clip : -1;
    m_previewPage->showClip(m_clipIndex);
    m_time = 0;
    if (m_clipIndex >= 0) {
        const Animation& a = s->character.animations[m_clipIndex];
        m_timeline->setClip(a.duration, clipFrameRate(a), clipKeyTimes(a));
    } else {
        m_timeline->setClip(0, 30, {});
    }
    applyPose();
}

void MainWindow::setPlaying(bool on) {
    if (on && m_clipIndex < 0) on = false;
    if (on) {
        // From the loop's start when the playhead is outside the loop (or at its end).
        if (m_timeline->hasLoop() && (m_time < m_timeline->loopIn() || m_time >= m_timeline->loopOut()))
            setPlaybackTime(m_timeline->loopIn());
        m_playClock.start();
        m_playTimer->start();
    } else {
        m_playTimer->stop();
    }
    for (VtkViewport* v : {m_sourceView, m_targetView}) v->setPlaybackMode(on);  // markers hidden, stand-ins play
    m_previewPage->showPlaying(on);
}

bool MainWindow::isPlaying() const { return m_playTimer->isActive(); }

void MainWindow::setPlaybackTime(double seconds) {
    m_time = std::max(0.0, seconds);
    applyPose();
}

void MainWindow::applyPose() {
    const LoadedCharacter* s = m_doc->source();
    if (!s) return;
    m_previewPage->showTime(m_time);
    const int shown = shownClip();
    // Skinned on the CPU straight into the views' vertex arrays (no pipeline rebuilt, no copies per frame).
    auto pose = [this](VtkViewport* view, SkinnedPositions& skin, const Character& c, int clip) {
        if (!skin.isBuiltFor(c)) skin.build(c);
        float* buffer = view->positionBuffer();
        if (!buffer || skin.vertexCount() != c.vertexCount()) return;
        skin.pose(c, clip, m_time, buffer);
        view->positionsWritten();
    };
    pose(m_sourceView, *m_sourceSkin, shownSource(), shown);
    const auto& rig = m_doc->state().transferred;
    const LoadedCharacter* t = m_doc->target();
    if (rig && t && rig->vertexCount() == t->character.vertexCount())
        pose(m_targetView, *m_targetSkin, *rig, shown >= 0 ? rig->findAnimation(s->character.animations[shown].name) : -1);
    refreshSkeletons();
}

int MainWindow::shownClip() const { return m_step == 5 ? m_clipIndex : -1; }

const Character& MainWindow::shownSource() const {
    // Step 4 shows the source as it posed it onto the target (the correspondence's source surface).
    const auto& posed = m_doc->state().posedSource;
    if (m_step == 3 && posed && m_doc->source() && posed->vertexCount() == m_doc->source()->character.vertexCount())
        return *posed;
    return m_doc->source()->character;
}

void MainWindow::setHeatJoint(int joint) {
    m_heatJointIndex = joint;
    m_previewPage->showHeatJoint(joint);
    if (joint < 0) {
        m_sourceView->setColorMode(VtkViewport::ColorMode::Shaded);
    }
    refreshHeat();
}

void MainWindow::setResidualHeat(bool on) {
    m_residual = on;
    if (!on) m_targetView->setColorMode(VtkViewport::ColorMode::Shaded);
    refreshHeat();
}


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
    const bool hide = m_previewPage->hidesPropJoints();
    m_sourcePanel->setPropJointsHidden(hide);
    m_targetPanel->setPropJointsHidden(hide);
    const LoadedCharacter* s = m_doc->source();
    if (!s) return;
    std::vector<char> drives(s->character.skeleton.jointCount(), 0);
    for (const Mesh& m : s->character.meshes)
        for (const auto& weights : m.skin.weights)
            for (const Influence& inf : weights)
                if (inf.joint >= 0 && inf.joint < static_cast<int>(drives.size()) && inf.weight > 0) drives[inf.joint] = 1;
    m_previewPage->filterPropJoints(drives);
}

}  // namespace rt::ui
