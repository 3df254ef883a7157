// VtkViewport's overlays: candidates, clusters and heat maps on the surface, marker spheres and labels,
// the skeleton and the highlighted joint, wireframe and background.
#include "ui/viewports/vtk_scene.h"

#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileInfo>
#include <QMimeData>
#include <QMouseEvent>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QCoreApplication>
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <QUrl>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace rt::ui {

namespace {

// The input of the candidate and the marker glyphs: a point per glyph and its RGB colour (array "color").
struct GlyphCloud {
    vtkNew<vtkPoints> points;
    vtkNew<vtkUnsignedCharArray> colors;

    GlyphCloud() {
        colors->SetNumberOfComponents(3);
        colors->SetName("color");
    }
    void add(const Eigen::Vector3d& p, const QColor& c) {
        points->InsertNextPoint(p.x(), p.y(), p.z());
        colors->InsertNextTuple3(c.red(), c.green(), c.blue());
    }
};

}  // namespace

Eigen::Vector3d VtkViewport::weldedPosition(int v) const {
    const auto& W = m_scene->surface.weldedV;
    if (v < 0 || v >= W.rows()) return Eigen::Vector3d::Zero();
    return W.row(v).transpose();
}

void VtkViewport::setCandidates(const std::vector<int>& weldedVertices) {
    m_candidates = weldedVertices;
    rebuildCandidateGlyphs();
    markNeedsRender();
}

void VtkViewport::rebuildCandidateGlyphs() {
    GlyphCloud glyphs;
    for (size_t i = 0; i < m_candidates.size(); ++i) {
        const QColor c = m_clusters.empty() ? QColor(250, 215, 60) : clusterColor(static_cast<int>(i));
        glyphs.add(weldedPosition(m_candidates[i]), c);
    }
    Scene& s = *m_scene;
    s.candidatePoints->Initialize();
    s.candidatePoints->SetPoints(glyphs.points);
    s.candidatePoints->GetPointData()->SetScalars(glyphs.colors);
    s.candidateMapper->SetScaleFactor(0.006 * meshScale());
}

void VtkViewport::setCandidatesVisible(bool on) {
    m_candidatesVisible = on;
    m_scene->candidateActor->SetVisibility(on && !m_playback);
    markNeedsRender();
}

void VtkViewport::setClusters(const std::vector<int>& clusterOfWelded) {
    m_clusters = clusterOfWelded;
    if (m_clusters.empty() && m_colorMode == ColorMode::Clusters) m_colorMode = ColorMode::Shaded;
    rebuildCandidateGlyphs();
    rebuildColors();
    emit colorModesChanged();
}

void VtkViewport::setHeatField(const std::vector<double>& weldedValues, double lo, double hi, const QString& title) {
    m_heat = weldedValues;
    m_heatLo = lo;
    m_heatHi = hi > lo ? hi : lo + 1.0;
    m_heatTitle = title;
    m_scene->heatBar->SetTitle(title.toUtf8().constData());
    if (m_heat.empty() && m_colorMode == ColorMode::Heat) m_colorMode = ColorMode::Shaded;
    rebuildColors();
    emit colorModesChanged();
}

void VtkViewport::setVertexColors(ColorMode mode, const std::vector<QColor>& weldedColors) {
    const int k = static_cast<int>(mode) - static_cast<int>(ColorMode::Joints);
    if (k < 0 || k >= 3) return;
    m_vertexColors[k] = weldedColors;
    if (weldedColors.empty() && m_colorMode == mode) m_colorMode = ColorMode::Shaded;
    if (m_colorMode == mode || m_shownMode == mode) rebuildColors();
    emit colorModesChanged();
}

bool VtkViewport::canShow(ColorMode mode) const {
    switch (mode) {
        case ColorMode::Shaded: return true;
        case ColorMode::Textured: return m_scene->texture != nullptr;
        case ColorMode::Clusters: return !m_clusters.empty();
        case ColorMode::Heat: return !m_heat.empty();
        default: return !m_vertexColors[static_cast<int>(mode) - static_cast<int>(ColorMode::Joints)].empty();
    }
}

void VtkViewport::setColorMode(ColorMode mode) {
    m_colorMode = mode;
    rebuildColors();
}

bool VtkViewport::hasTexture() const { return m_scene->texture != nullptr; }

void VtkViewport::rebuildColors() {
    Scene& s = *m_scene;
    const auto& wo = s.surface.weldedOf;
    const int n = static_cast<int>(wo.size());
    auto* pd = s.mesh->GetPointData();
    pd->RemoveArray("cluster");
    pd->RemoveArray("heat");
    s.meshActor->SetTexture(nullptr);
    s.meshMapper->ScalarVisibilityOff();
    s.heatBar->SetVisibility(false);
    ColorMode mode = canShow(m_colorMode) ? m_colorMode : ColorMode::Shaded;
    if (mode == ColorMode::Textured) {
        s.meshActor->SetTexture(s.texture);
        s.meshActor->GetProperty()->SetColor(1, 1, 1);
    } else {
        s.meshActor->GetProperty()->SetColor(0.82, 0.80, 0.76);
    }
    if (mode == ColorMode::Clusters || mode >= ColorMode::Joints) {
        const std::vector<QColor>* given = mode >= ColorMode::Joints ? &m_vertexColors[static_cast<int>(mode) - static_cast<int>(ColorMode::Joints)] : nullptr;
        vtkNew<vtkUnsignedCharArray> colors;
        colors->SetNumberOfComponents(3);
        colors->SetName("cluster");
        colors->SetNumberOfTuples(n);
        for (int i = 0; i < n; ++i) {
            const int w = wo[i];
            QColor c(200, 200, 200);
            if (given && w >= 0 && w < static_cast<int>(given->size())) c = (*given)[w];
            else if (!given && w >= 0 && w < static_cast<int>(m_clusters.size()) && m_clusters[w] >= 0) c = clusterColor(m_clusters[w]);
            colors->SetTuple3(i, c.red(), c.green(), c.blue());
        }
        pd->AddArray(colors);
        s.meshMapper->SetColorModeToDirectScalars();
        s.meshMapper->SetScalarModeToUsePointFieldData();
        s.meshMapper->SelectColorArray("cluster");
        s.meshMapper->ScalarVisibilityOn();
    } else if (mode == ColorMode::Heat) {
        vtkNew<vtkFloatArray> heat;
        heat->SetName("heat");
        heat->SetNumberOfTuples(n);
        for (int i = 0; i < n; ++i) {
            const int w = wo[i];
            heat->SetValue(i, w >= 0 && w < static_cast<int>(m_heat.size()) ? m_heat[w] : m_heatLo);
        }
        pd->AddArray(heat);
        s.heatTable->SetTableRange(m_heatLo, m_heatHi);
        s.meshMapper->SetLookupTable(s.heatTable);
        s.meshMapper->SetColorModeToMapScalars();
        s.meshMapper->SetScalarModeToUsePointFieldData();
        s.meshMapper->SelectColorArray("heat");
        s.meshMapper->SetScalarRange(m_heatLo, m_heatHi);
        s.meshMapper->UseLookupTableScalarRangeOff();
        s.meshMapper->ScalarVisibilityOn();
        s.heatBar->SetVisibility(true);
    }
    s.mesh->Modified();
    markNeedsRender();
    if (mode != m_shownMode) {
        m_shownMode = mode;
        emit colorModeShown(mode);
    }
}

void VtkViewport::setMarkers(const std::vector<ViewportMarker>& markers) {
    m_markers = markers;
    rebuildMarkers();
    markNeedsRender();
}

void VtkViewport::rebuildMarkers() {
    Scene& s = *m_scene;
    for (auto& l : s.labels) s.overlay->RemoveActor(l);
    s.labels.clear();
    GlyphCloud glyphs;
    vtkNew<vtkFloatArray> scale;
    scale->SetName("scale");
    const double r = 0.009 * meshScale();
    for (const auto& m : m_markers) {
        if (m.vertex < 0 || m.vertex >= s.surface.weldedV.rows()) continue;
        const Eigen::Vector3d p = weldedPosition(m.vertex);
        glyphs.add(p, m.selected ? m.color.lighter(140) : m.color);
        scale->InsertNextValue(float(m.selected ? 1.8 * r : r));
        auto label = vtkSmartPointer<vtkBillboardTextActor3D>::New();
        label->SetInput(QString::number(m.number).toUtf8().constData());
        label->SetPosition(p.x(), p.y(), p.z());
        label->SetDisplayOffset(8, 6);
        label->GetTextProperty()->SetFontSize(m.selected ? 20 : 15);
        label->GetTextProperty()->SetBold(true);
        label->GetTextProperty()->SetColor(m.color.redF(), m.color.greenF(), m.color.blueF());
        label->GetTextProperty()->SetBackgroundColor(0, 0, 0);
        label->GetTextProperty()->SetBackgroundOpacity(m.selected ? 0.8 : 0.45);
        label->PickableOff();
        label->SetVisibility(!m_playback);
        s.overlay->AddActor(label);
        s.labels.push_back(label);
    }
    s.markerPoints->Initialize();
    s.markerPoints->SetPoints(glyphs.points);
    s.markerPoints->GetPointData()->AddArray(glyphs.colors);
    s.markerPoints->GetPointData()->AddArray(scale);
    s.markerMapper->SetScaleFactor(1.0);
}

void VtkViewport::setSkeleton(const Eigen::MatrixX3d& joints, const std::vector<int>& parents) {
    m_skeletonJoints = joints;
    m_skeletonParents = parents;
    Scene& s = *m_scene;
    s.bones->Initialize();
    const bool any = joints.rows() > 0;
    if (any) {
        s.bones->SetPoints(toPoints(joints));
        vtkNew<vtkCellArray> lines;
        for (Eigen::Index j = 0; j < joints.rows(); ++j) {
            const int p = j < static_cast<Eigen::Index>(parents.size()) ? parents[j] : -1;
            if (p < 0) continue;
            const vtkIdType ids[2] = {p, j};
            lines->InsertNextCell(2, ids);
        }
        s.bones->SetLines(lines);
        const double scale = meshScale() > 0 ? meshScale() : 1.0;
        s.boneTubes->SetRadius(0.0035 * scale);
        s.jointMapper->SetScaleFactor(0.006 * scale);
    }
    s.bones->Modified();
    s.boneActor->SetVisibility(any);
    s.jointActor->SetVisibility(any);
    updateHighlight();
    markNeedsRender();
}

void VtkViewport::setHighlightedJoint(int joint) {
    if (joint == m_highlightedJoint) return;
    m_highlightedJoint = joint;
    updateHighlight();
    markNeedsRender();
}

bool VtkViewport::isHighlightShown() const { return m_scene->highlightActor->GetVisibility() != 0; }

void VtkViewport::updateHighlight() {
    Scene& s = *m_scene;
    const bool on = s.boneActor->GetVisibility() && m_highlightedJoint >= 0 && m_highlightedJoint < m_skeletonJoints.rows();
    if (on) {
        const Eigen::RowVector3d c = m_skeletonJoints.row(m_highlightedJoint);
        s.highlightSphere->SetCenter(c.x(), c.y(), c.z());
        s.highlightSphere->SetRadius(0.012 * (meshScale() > 0 ? meshScale() : 1.0));
    }
    s.highlightActor->SetVisibility(on);
}

void VtkViewport::setSkeletonVisible(bool on) {
    const bool any = m_scene->bones->GetNumberOfPoints() > 0;
    m_scene->boneActor->SetVisibility(on && any);
    m_scene->jointActor->SetVisibility(on && any);
    updateHighlight();
    markNeedsRender();
}

void VtkViewport::setWireframe(bool on) {
    m_wireframe = on;
    auto rep = [on](vtkActor* a) {
        if (on)
            a->GetProperty()->SetRepresentationToWireframe();
        else
            a->GetProperty()->SetRepresentationToSurface();
    };
    rep(m_scene->meshActor);
    for (auto& l : m_scene->lods) rep(l.actor);
    markNeedsRender();
}

void VtkViewport::setBackground(const QColor& c) {
    m_background = c;
    m_scene->renderer->SetBackground(c.redF(), c.greenF(), c.blueF());
    markNeedsRender();
}

}  // namespace rt::ui
