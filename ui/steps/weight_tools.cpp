#include "ui/steps/weight_tools.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

#include "core/correspondence/closest_point.h"
#include "core/rig/joint_symmetry.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/steps/page_widgets.h"
#include "ui/symmetric_markers.h"
#include "ui/viewports/vtk_viewport.h"

namespace rt::ui {

WeightTools::WeightTools(Document* doc, VtkViewport* target, std::function<int()> joint, QWidget* parent)
    : QWidget(parent), m_doc(doc), m_view(target), m_joint(std::move(joint)) {
    setObjectName("weightTools");
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(0, 0, 0, 0);
    row->addWidget(new QLabel(tr("weights:")));
    auto button = [&](const QString& text, const QString& name, const QString& tip, auto fn) {
        QPushButton* b = namedButton(text, name, tip);
        connect(b, &QPushButton::clicked, this, fn);
        row->addWidget(b);
        return b;
    };
    button(tr("Smooth"), "smoothWeights", tr("Three averaging passes over the chosen joint's weights (all joints' without one)"),
           [this] { smooth(); });
    button(tr("Normalise"), "normalizeWeights", tr("Every vertex's weights scaled to sum 1"), [this] { normalize(); });
    button(tr("Mirror L→R"), "mirrorWeights", tr("The right side takes the left side's weights, joints mirrored"),
           [this] { mirrorLeftToRight(); });
    m_paint = button(tr("Paint (B)"), "paintWeights", tr("Brush: a left drag on the target view paints the chosen joint"),
                     [this](bool on) { setPainting(on); });
    m_paint->setCheckable(true);
    m_paint->setShortcut(QKeySequence("B"));
    m_mode = new QComboBox;
    m_mode->setObjectName("brushMode");
    m_mode->addItems({tr("add"), tr("subtract"), tr("smooth")});
    m_radius = new QDoubleSpinBox;
    m_radius->setObjectName("brushRadius");
    m_radius->setRange(0.5, 50);
    m_radius->setValue(5);
    m_radius->setSuffix(tr(" %"));
    m_radius->setToolTip(tr("Brush radius, share of the target's diagonal"));
    m_strength = new QDoubleSpinBox;
    m_strength->setObjectName("brushStrength");
    m_strength->setRange(0.01, 1);
    m_strength->setSingleStep(0.05);
    m_strength->setValue(0.2);
    m_strength->setToolTip(tr("Brush strength per dab (weight added or taken at the centre)"));
    row->addWidget(m_mode);
    row->addWidget(m_radius);
    row->addWidget(m_strength);
    row->addStretch(1);
    connect(m_view, &VtkViewport::paintStroke, this, &WeightTools::stroke);
}

QString WeightTools::jointName(int joint) const {
    const auto& rig = m_doc->state().transferred;
    return rig && joint >= 0 && joint < rig->skeleton.jointCount() ? QString::fromStdString(rig->skeleton.joints[joint].name)
                                                                   : tr("all joints");
}

bool WeightTools::ready(bool needJoint) {
    const auto& rig = m_doc->state().transferred;
    if (!rig || !m_doc->target() || rig->vertexCount() != m_doc->target()->character.vertexCount()) {
        emit message(tr("weight touch-up: run the transfer first (step 5)"));
        return false;
    }
    if (needJoint && (m_joint() < 0 || m_joint() >= rig->skeleton.jointCount())) {
        emit message(tr("weight touch-up: choose the joint first (weights of joint, or Shift+click its bone)"));
        return false;
    }
    return true;
}

void WeightTools::commit(const VertexWeights& W, const QString& text) {
    // The changed vertices join the project's edits (absolute weights: applying them again changes nothing).
    const VertexWeights current = weldedWeights(*m_doc->state().transferred, m_doc->target()->welded);
    auto edits = m_doc->state().weightEdits;
    int changed = 0;
    for (size_t v = 0; v < W.size() && v < current.size(); ++v) {
        bool same = W[v].size() == current[v].size();
        for (size_t i = 0; same && i < W[v].size(); ++i)
            same = W[v][i].joint == current[v][i].joint && std::abs(W[v][i].weight - current[v][i].weight) < 1e-9;
        if (!same) edits[static_cast<int>(v)] = W[v], ++changed;
    }
    if (changed == 0) {
        emit message(tr("%1: no weight changed").arg(text));
        return;
    }
    commands::editWeights(*m_doc, edits, text);
    emit message(tr("%1: %2 vertices").arg(text).arg(changed));
}

void WeightTools::smooth() {
    if (!ready(false)) return;
    const TriMesh& mesh = m_doc->target()->welded.mesh;
    VertexWeights W = weldedWeights(*m_doc->state().transferred, m_doc->target()->welded);
    const auto neighbours = vertexAdjacency(mesh);
    for (int pass = 0; pass < 3; ++pass) smoothWeights(W, neighbours, std::vector<double>(W.size(), 0.5), m_joint());
    commit(W, tr("Smooth weights (%1)").arg(jointName(m_joint())));
}

void WeightTools::normalize() {
    if (!ready(false)) return;
    VertexWeights W = weldedWeights(*m_doc->state().transferred, m_doc->target()->welded);
    normalizeWeights(W);
    commit(W, tr("Normalise weights"));
}

void WeightTools::mirrorLeftToRight() {
    if (!ready(false)) return;
    const Character& rig = *m_doc->state().transferred;
    const TriMesh& mesh = m_doc->target()->welded.mesh;
    MirrorPlane plane = findMirrorPlane(mesh);
    if (plane.normal.x() < 0) plane.normal = -plane.normal, plane.offset = -plane.offset;  // +x: the left side
    const JointSymmetry joints = findJointSymmetry(rig.skeleton, &mesh);
    ClosestPointTree tree;
    tree.build(mesh);
    std::vector<int> mirrorOf(mesh.vertexCount(), -1);
    std::vector<char> receive(mesh.vertexCount(), 0);
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        const Eigen::Vector3d x = mesh.V.row(v).transpose();
        if (plane.normal.dot(x) - plane.offset >= 0) continue;  // the left side keeps its weights
        const auto hit = tree.closest(plane.reflect(x));
        if (!hit.point.isValid()) continue;
        int corner;
        hit.point.bary.maxCoeff(&corner);
        mirrorOf[v] = mesh.F(hit.point.face, corner);
        receive[v] = 1;
    }
    VertexWeights W = weldedWeights(rig, m_doc->target()->welded);
    mirrorWeights(W, mirrorOf, joints.mirror, receive);
    commit(W, tr("Mirror weights left to right (%1 joint pairs)").arg(joints.pairs));
}

void WeightTools::setPainting(bool on) {
    if (on && !ready(m_mode->currentIndex() != static_cast<int>(Brush::Smooth))) on = false;
    const QSignalBlocker block(m_paint);
    m_paint->setChecked(on);
    m_view->setPaintMode(on);
    emit message(on ? tr("paint mode: drag on the target view to %1 %2 (B ends it)").arg(m_mode->currentText()).arg(jointName(m_joint()))
                    : tr("paint mode ended"));
}

bool WeightTools::isPainting() const { return m_view->isPaintMode(); }

void WeightTools::setBrush(Brush mode, double radiusShare, double strength) {
    m_mode->setCurrentIndex(static_cast<int>(mode));
    m_radius->setValue(100 * radiusShare);
    m_strength->setValue(strength);
}

void WeightTools::stroke(int phase, int vertex) {
    if (phase == 0) {
        if (!ready(m_mode->currentIndex() != static_cast<int>(Brush::Smooth))) return;
        m_before = weldedWeights(*m_doc->state().transferred, m_doc->target()->welded);
        m_working = m_before;
        if (m_neighbours.size() != m_working.size()) m_neighbours = vertexAdjacency(m_doc->target()->welded.mesh);
        m_stroking = true;
        m_lastDab = -1;
        dab(vertex);
    } else if (phase == 1 && m_stroking) {
        dab(vertex);
    } else if (phase == 2 && m_stroking) {
        m_stroking = false;
        commit(m_working, tr("Paint %1 (%2)").arg(jointName(m_joint())).arg(m_mode->currentText()));
    }
}

void WeightTools::dab(int vertex) {
    const TriMesh& mesh = m_doc->target()->welded.mesh;
    if (vertex < 0 || vertex >= mesh.vertexCount() || vertex == m_lastDab) return;
    m_lastDab = vertex;
    std::vector<double> amount = brushFalloff(mesh, mesh.V.row(vertex).transpose(), m_radius->value() / 100 * boundingBoxDiagonal(mesh.V));
    const int joint = m_joint();
    switch (static_cast<Brush>(m_mode->currentIndex())) {
        case Brush::Add: paintWeight(m_working, amount, joint, m_strength->value()); break;
        case Brush::Subtract: paintWeight(m_working, amount, joint, -m_strength->value()); break;
        case Brush::Smooth:
            for (double& a : amount) a *= m_strength->value() * 2.5;
            smoothWeights(m_working, m_neighbours, amount, joint);
            break;
    }
    if (joint >= 0) {  // the stroke so far, shown at once
        std::vector<double> heat(m_working.size(), 0.0);
        for (size_t v = 0; v < heat.size(); ++v)
            for (const Influence& i : m_working[v])
                if (i.joint == joint) heat[v] += i.weight;
        m_view->setHeatField(heat, 0, 1, jointName(joint));
        m_view->setColorMode(VtkViewport::ColorMode::Heat);
    }
}

}  // namespace rt::ui
