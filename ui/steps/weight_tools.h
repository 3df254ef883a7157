#pragma once
// Step 6's weight touch-up on the transferred rig: smooth, normalise, mirror left to right, and a brush that
// adds, subtracts or smooths the chosen joint's weight. Each action and each brush stroke is one undo step
// (commands::editWeights); the edits stay with the project and go into the export.
#include <QWidget>
#include <functional>
#include <vector>

#include "core/rig/weight_touchup.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QPushButton;

namespace rt::ui {

class Document;
class VtkViewport;

class WeightTools : public QWidget {
    Q_OBJECT
public:
    enum class Brush { Add = 0, Subtract = 1, Smooth = 2 };
    /// `joint()`: the joint the tools work on (the preview's "weights of joint"; -1: all joints, for smoothing).
    WeightTools(Document* doc, VtkViewport* target, std::function<int()> joint, QWidget* parent = nullptr);

    /// Three averaging passes over the joint's weights (all joints' when none is chosen).
    void smooth();
    void normalize();
    /// The character's right side takes its left side's weights, joints mirrored (findJointSymmetry) across
    /// the surface's mirror plane. The left side: +x of the plane (the character's left, facing +z).
    void mirrorLeftToRight();
    /// The brush: a left drag on the target view paints while on (B).
    void setPainting(bool on);
    bool isPainting() const;
    void setBrush(Brush mode, double radiusShare, double strength);
    QPushButton* paintButton() const { return m_paint; }

signals:
    void message(const QString& text);

private:
    void stroke(int phase, int vertex);
    void dab(int vertex);
    bool ready(bool needJoint);
    void commit(const VertexWeights& W, const QString& text);
    QString jointName(int joint) const;

    Document* m_doc;
    VtkViewport* m_view;
    std::function<int()> m_joint;
    QPushButton* m_paint = nullptr;
    QComboBox* m_mode = nullptr;
    QDoubleSpinBox* m_radius = nullptr;   ///< % of the target's diagonal
    QDoubleSpinBox* m_strength = nullptr;
    // The stroke under way: the weights before it and as painted so far.
    VertexWeights m_before, m_working;
    std::vector<std::vector<int>> m_neighbours;
    bool m_stroking = false;
    int m_lastDab = -1;
};

}  // namespace rt::ui
