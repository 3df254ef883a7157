// VtkViewport's surface: the mesh, its texture, posed positions and normals, the decimated stand-ins and
// the level of detail while the camera moves.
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

// ---- scene content ----------------------------------------------------------------------------

namespace {

/// A decimated stand-in and how its points follow the full surface when it is posed.
struct StandInLevel {
    vtkSmartPointer<vtkPolyData> mesh;
    std::vector<int> nearest, faces;
    std::vector<float> bindPoints;
};
using Levels = std::vector<StandInLevel>;

/// The ladder of stand-ins of `plain` (kLodTriangles, each decimated from the previous one).
Levels standInLevels(vtkSmartPointer<vtkPolyData> plain) {
    std::vector<vtkSmartPointer<vtkPolyData>> out;
    vtkSmartPointer<vtkPolyData> from = plain;
    for (int target : kLodTriangles) {
        const vtkIdType have = from->GetNumberOfPolys();
        if (target * 3 > have * 2) continue;  // less than a third fewer: not worth a level
        vtkNew<vtkQuadricDecimation> dec;
        dec->SetInputData(from);
        dec->SetTargetReduction(1.0 - double(target) / have);
        dec->VolumePreservationOn();
        vtkNew<vtkPolyDataNormals> normals;
        normals->SetInputConnection(dec->GetOutputPort());
        normals->SplittingOff();
        normals->ConsistencyOff();
        normals->Update();
        vtkSmartPointer<vtkPolyData> level = normals->GetOutput();
        out.push_back(level);
        from = level;
    }
    // Each stand-in point follows its nearest vertex of the full mesh when the surface is posed.
    vtkNew<vtkStaticPointLocator> locator;
    locator->SetDataSet(plain);
    locator->BuildLocator();
    Levels levels;
    for (const auto& mesh : out) {
        StandInLevel l;
        l.mesh = mesh;
        vtkPoints* pts = mesh->GetPoints();
        if (pts->GetDataType() != VTK_FLOAT) {  // posed in place as floats
            vtkNew<vtkPoints> floats;
            floats->SetDataTypeToFloat();
            floats->DeepCopy(pts);
            mesh->SetPoints(floats);
            pts = mesh->GetPoints();
        }
        const vtkIdType np = pts->GetNumberOfPoints();
        l.nearest.resize(np);
        l.bindPoints.resize(3 * np);
        for (vtkIdType i = 0; i < np; ++i) {
            double x[3];
            pts->GetPoint(i, x);
            l.nearest[i] = static_cast<int>(locator->FindClosestPoint(x));
            for (int k = 0; k < 3; ++k) l.bindPoints[3 * i + k] = static_cast<float>(x[k]);
        }
        vtkCellArray* polys = mesh->GetPolys();
        vtkIdType count;
        const vtkIdType* ids;
        for (polys->InitTraversal(); polys->GetNextCell(count, ids);)
            if (count == 3) l.faces.insert(l.faces.end(), {int(ids[0]), int(ids[1]), int(ids[2])});
        levels.push_back(std::move(l));
    }
    return levels;
}

}  // namespace

bool VtkViewport::hasSurface() const { return m_scene->surface.V.rows() > 0; }

double VtkViewport::meshScale() const {
    const auto& V = m_scene->surface.V;
    if (V.rows() == 0) return 1.0;
    return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

void VtkViewport::clear() {
    setSurface(ViewportSurface{});
    setCandidates({});
    setClusters({});
    setMarkers({});
    setSkeleton({}, {});
}

void VtkViewport::setSurface(const ViewportSurface& surface) {
    Scene& s = *m_scene;
    s.surface = surface;
    const int n = static_cast<int>(surface.V.rows());
    if (s.surface.weldedOf.empty()) {
        s.surface.weldedOf.resize(n);
        for (int i = 0; i < n; ++i) s.surface.weldedOf[i] = i;
    }
    if (s.surface.weldedV.rows() == 0) s.surface.weldedV = surface.V;

    s.mesh->Initialize();
    s.normals = nullptr;
    s.mesh->SetPoints(toPoints(surface.V));
    m_weldedCount = 0;
    for (int x : s.surface.weldedOf) m_weldedCount = std::max(m_weldedCount, x + 1);
    s.bind.resize(3 * static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) s.bind[3 * i + k] = static_cast<float>(surface.V(i, k));
    vtkNew<vtkCellArray> polys;
    for (Eigen::Index f = 0; f < surface.F.rows(); ++f) {
        const vtkIdType ids[3] = {surface.F(f, 0), surface.F(f, 1), surface.F(f, 2)};
        polys->InsertNextCell(3, ids);
    }
    s.mesh->SetPolys(polys);
    if (surface.UV.rows() == n && n > 0) {
        vtkNew<vtkFloatArray> tc;
        tc->SetNumberOfComponents(2);
        tc->SetNumberOfTuples(n);
        for (int i = 0; i < n; ++i) tc->SetTuple2(i, surface.UV(i, 0), 1.0 - surface.UV(i, 1));  // VTK: origin bottom-left
        tc->SetName("uv");
        s.mesh->GetPointData()->SetTCoords(tc);
    }
    setPositions(surface.V);  // normals

    loadTexture(surface.texturePath);
    computeStandIns();
    setInteractiveLod(false);
    rebuildColors();
    resetView();
    emit colorModesChanged();
}

void VtkViewport::loadTexture(const QString& path) {
    Scene& s = *m_scene;
    s.texture = nullptr;
    if (!path.isEmpty() && QFileInfo::exists(path)) {
        vtkNew<vtkImageReader2Factory> factory;
        vtkSmartPointer<vtkImageReader2> reader;
        reader.TakeReference(factory->CreateImageReader2(path.toLocal8Bit().constData()));
        if (reader) {
            reader->SetFileName(path.toLocal8Bit().constData());
            reader->Update();
            s.texture = vtkSmartPointer<vtkTexture>::New();
            s.texture->SetInputConnection(reader->GetOutputPort());
            s.texture->InterpolateOn();
            s.texture->MipmapOn();
        }
    }
}

void VtkViewport::computeStandIns() {
    Scene& s = *m_scene;
    const ViewportSurface& surface = s.surface;
    // The decimated stand-ins, computed once per mesh on a worker thread (seconds for 250k triangles),
    // each level from the previous one: until they are ready, interaction uses the full mesh at reduced
    // resolution.
    setInteractiveLod(false);
    for (auto& l : s.lods) {
        l.mesh = nullptr;
        l.actor->SetVisibility(false);
    }
    s.lodCount = 0;
    s.lodStale = false;
    m_lodStep = 0;
    const quint64 generation = ++m_lodGeneration;
    if (surface.F.rows() > kLodThreshold) {
        auto plain = vtkSmartPointer<vtkPolyData>::New();
        plain->DeepCopy(s.mesh);
        plain->GetPointData()->Initialize();
        auto future = QtConcurrent::run([plain] { return standInLevels(plain); });
        auto* watcher = new QFutureWatcher<Levels>(this);
        connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, generation] {
            watcher->deleteLater();
            if (generation != m_lodGeneration) return;  // the mesh changed meanwhile
            const Levels levels = watcher->result();
            Scene& sc = *m_scene;
            sc.lodCount = static_cast<int>(std::min<size_t>(levels.size(), sc.lods.size()));
            for (int i = 0; i < sc.lodCount; ++i) {
                auto& l = sc.lods[i];
                l.mesh = levels[i].mesh;
                l.nearest = levels[i].nearest;
                l.faces = levels[i].faces;
                l.bindPoints = levels[i].bindPoints;
                l.normals = nullptr;
                l.mapper->SetInputData(l.mesh);
            }
            deformStandIns();  // the surface may be posed already
            if (m_playback) setInteractiveLod(true);
        });
        watcher->setFuture(future);
    }
}

void VtkViewport::setPositions(const Eigen::MatrixX3d& V) {
    if (V.rows() != m_scene->surface.V.rows()) return;
    float* p = positionBuffer();
    if (!p) return;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
        for (int k = 0; k < 3; ++k) p[3 * i + k] = static_cast<float>(V(i, k));
    positionsWritten();
}

float* VtkViewport::positionBuffer() {
    vtkPoints* pts = m_scene->mesh->GetPoints();
    if (!pts || pts->GetNumberOfPoints() == 0 || pts->GetNumberOfPoints() != m_scene->surface.V.rows()) return nullptr;
    auto* data = vtkFloatArray::SafeDownCast(pts->GetData());
    return data ? data->GetPointer(0) : nullptr;
}

void VtkViewport::positionsWritten() {
    Scene& s = *m_scene;
    const float* p = positionBuffer();
    if (!p) return;
    const Eigen::Index n = s.surface.V.rows();
    for (Eigen::Index i = 0; i < n; ++i) s.surface.V.row(i) << p[3 * i], p[3 * i + 1], p[3 * i + 2];
    const auto& wo = s.surface.weldedOf;
    if (s.surface.weldedV.rows() != m_weldedCount) s.surface.weldedV = Eigen::MatrixX3d::Zero(m_weldedCount, 3);
    for (Eigen::Index i = 0; i < n; ++i)
        if (wo[i] >= 0) s.surface.weldedV.row(wo[i]) = s.surface.V.row(i);  // -1: a vertex no face uses
    s.mesh->GetPoints()->Modified();
    // While a stand-in plays, the full surface's normals wait until it is shown again.
    if (m_playback && m_lodActive) m_normalsStale = true;
    else updateNormals();
    deformStandIns();
    s.mesh->Modified();
    if (m_playback) {
        m_overlayStale = true;  // markers and candidates are hidden while playing
    } else {
        if (!m_candidates.empty()) rebuildCandidateGlyphs();
        if (!m_markers.empty()) rebuildMarkers();
    }
    markNeedsRender();
}

namespace {

/// Area-weighted vertex normals of triangles `F` (#f×3 indices) over `P` (#n×3 floats), accumulated per
/// `group[v]` (the welded vertex: smooth across UV seams) and written to `out` (#n×3).
template <class FaceAt>
void vertexNormals(const float* P, Eigen::Index faceCount, FaceAt face, const std::vector<int>* group, int groups,
                   std::vector<float>& sum, float* out, Eigen::Index n) {
    sum.assign(3 * static_cast<size_t>(groups), 0.0f);
    auto at = [&](int v) { return group ? (*group)[v] : v; };
    for (Eigen::Index f = 0; f < faceCount; ++f) {
        int v[3];
        face(f, v);
        const float* a = P + 3 * v[0];
        const float* b = P + 3 * v[1];
        const float* c = P + 3 * v[2];
        const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const float nf[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; ++k) {
            float* acc = &sum[3 * static_cast<size_t>(at(v[k]))];
            acc[0] += nf[0], acc[1] += nf[1], acc[2] += nf[2];
        }
    }
    for (Eigen::Index i = 0; i < n; ++i) {
        const int g = at(static_cast<int>(i));
        float* o = out + 3 * i;
        if (g < 0) {
            o[0] = o[1] = o[2] = 0;
            continue;
        }
        const float* acc = &sum[3 * static_cast<size_t>(g)];
        const float len = std::sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);
        const float inv = len > 0 ? 1.0f / len : 0.0f;
        o[0] = acc[0] * inv, o[1] = acc[1] * inv, o[2] = acc[2] * inv;
    }
}

vtkFloatArray* normalsArray(vtkSmartPointer<vtkFloatArray>& normals, vtkPolyData* mesh, vtkIdType n) {
    if (!normals || normals->GetNumberOfTuples() != n || mesh->GetPointData()->GetNormals() != normals) {
        normals = vtkSmartPointer<vtkFloatArray>::New();
        normals->SetNumberOfComponents(3);
        normals->SetNumberOfTuples(n);
        mesh->GetPointData()->SetNormals(normals);
    }
    return normals;
}

}  // namespace

void VtkViewport::updateNormals() {
    Scene& s = *m_scene;
    m_normalsStale = false;
    const float* p = positionBuffer();
    if (!p) return;
    const Eigen::Index n = s.surface.V.rows();
    const auto& F = s.surface.F;
    vtkFloatArray* normals = normalsArray(s.normals, s.mesh, n);
    vertexNormals(p, F.rows(), [&](Eigen::Index f, int* v) { v[0] = F(f, 0), v[1] = F(f, 1), v[2] = F(f, 2); },
                  &s.surface.weldedOf, m_weldedCount, s.normalSum, normals->GetPointer(0), n);
    normals->Modified();
}

void VtkViewport::deformStandIns() {
    Scene& s = *m_scene;
    const float* p = positionBuffer();
    if (!p || s.bind.size() != 3 * static_cast<size_t>(s.surface.V.rows())) return;
    std::vector<float> scratch;
    for (int i = 0; i < s.lodCount; ++i) {
        auto& l = s.lods[i];
        if (!l.mesh || l.nearest.empty()) continue;
        auto* data = vtkFloatArray::SafeDownCast(l.mesh->GetPoints()->GetData());
        if (!data || data->GetNumberOfTuples() != static_cast<vtkIdType>(l.nearest.size())) continue;
        float* q = data->GetPointer(0);
        for (size_t k = 0; k < l.nearest.size(); ++k) {
            const size_t v = 3 * static_cast<size_t>(l.nearest[k]);
            for (int c = 0; c < 3; ++c) q[3 * k + c] = l.bindPoints[3 * k + c] + (p[v + c] - s.bind[v + c]);
        }
        const vtkIdType np = data->GetNumberOfTuples();
        vtkFloatArray* normals = normalsArray(l.normals, l.mesh, np);
        vertexNormals(q, static_cast<Eigen::Index>(l.faces.size() / 3),
                      [&](Eigen::Index f, int* v) { v[0] = l.faces[3 * f], v[1] = l.faces[3 * f + 1], v[2] = l.faces[3 * f + 2]; },
                      nullptr, static_cast<int>(np), scratch, normals->GetPointer(0), np);
        normals->Modified();
        data->Modified();
        l.mesh->Modified();
    }
}

void VtkViewport::setPlaybackMode(bool on) {
    if (on == m_playback) return;
    m_playback = on;
    Scene& s = *m_scene;
    s.markerActor->SetVisibility(!on);
    s.candidateActor->SetVisibility(!on && m_candidatesVisible);
    for (auto& l : s.labels) l->SetVisibility(!on);
    if (on) {
        setInteractiveLod(true);  // the stand-in plays (when the mesh has one), at the interaction resolution
    } else {
        setInteractiveLod(false);
        if (m_normalsStale) updateNormals();
        if (m_overlayStale) {
            m_overlayStale = false;
            if (!m_candidates.empty()) rebuildCandidateGlyphs();
            if (!m_markers.empty()) rebuildMarkers();
        }
    }
    markNeedsRender();
}

// ---- level of detail ---------------------------------------------------------------------------

bool VtkViewport::waitForLod(int timeoutMs) {
    QElapsedTimer t;
    t.start();
    while (hasSurface() && m_scene->surface.F.rows() > kLodThreshold && m_scene->lodCount == 0 && t.elapsed() < timeoutMs)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    return m_scene->lodCount > 0;
}

void VtkViewport::setInteractiveLod(bool on) {
    Scene& s = *m_scene;
    on = on && m_lodEnabled;
    if (!on && m_normalsStale) updateNormals();  // the full surface is shown again
    const bool use = on && s.lodCount > 0 && !s.lodStale;
    if (on == m_interactive && use == m_lodActive) return;
    if (on && !m_interactive) {
        m_frameClock.invalidate();
        m_stepFrames.clear();
    }
    m_interactive = on;
    m_lodActive = use;
    m_lodStep = std::clamp(m_lodStep, 0, std::max(0, s.lodCount - 1));
    showLodStep();
    // While the camera moves, render 16 % of the pixels and let the blit into Qt's framebuffer scale
    // them up (GL_LINEAR); the still frame is full resolution again.
    m_renderScale = on ? kInteractionRenderScale : 1.0;
    s.window->SetMultiSamples(on ? 0 : m_stillMultiSamples);
    applyRenderSize();
}

void VtkViewport::showLodStep() {
    Scene& s = *m_scene;
    s.meshActor->SetVisibility(!m_lodActive);
    for (int i = 0; i < static_cast<int>(s.lods.size()); ++i) s.lods[i].actor->SetVisibility(m_lodActive && i == m_lodStep);
}

void VtkViewport::adaptInteraction(double frameMs) {
    // The ladder: two frames in a row over the budget step to the next coarser stand-in; six frames
    // under a third of it step back to the finer one (a level has about 2.5× the triangles of the next,
    // so the finer one then still fits). The step is kept for the next interaction.
    if (!m_lodActive) return;
    if (m_skipFrames > 0) {  // the first frame of a new level pays its buffer upload
        --m_skipFrames;
        return;
    }
    m_lastInteractionMs = frameMs;
    m_stepFrames.push_back(frameMs);
    if (m_stepFrames.size() > 6) m_stepFrames.erase(m_stepFrames.begin());  // the rules look back six frames
    const int n = static_cast<int>(m_stepFrames.size());
    int step = m_lodStep;
    if (n >= 2 && m_stepFrames[n - 1] > m_interactionBudgetMs && m_stepFrames[n - 2] > m_interactionBudgetMs)
        step = std::min(m_lodStep + 1, m_scene->lodCount - 1);
    else if (n >= 6 && std::all_of(m_stepFrames.end() - 6, m_stepFrames.end(), [this](double ms) { return ms < m_interactionBudgetMs / 3; }))
        step = std::max(m_lodStep - 1, 0);
    if (step == m_lodStep) return;
    m_lodStep = step;
    m_stepFrames.clear();
    m_skipFrames = 1;
    showLodStep();
    markNeedsRender();
}

void VtkViewport::scheduleFullDetail() {
    if (m_interactive) m_fullDetailTimer.start();
}

int VtkViewport::displayedTriangleCount() const {
    if (m_lodActive) return static_cast<int>(m_scene->lods[m_lodStep].mesh->GetNumberOfPolys());
    return static_cast<int>(m_scene->surface.F.rows());
}

int VtkViewport::lodTriangleCount(int level) const {
    const Scene& s = *m_scene;
    if (level < 0 || level >= s.lodCount) return 0;
    return static_cast<int>(s.lods[level].mesh->GetNumberOfPolys());
}

int VtkViewport::lodLevelCount() const { return m_scene->lodCount; }

void VtkViewport::setLodStep(int level) {
    m_lodStep = std::clamp(level, 0, std::max(0, m_scene->lodCount - 1));
    m_stepFrames.clear();
    showLodStep();
    markNeedsRender();
}

}  // namespace rt::ui
