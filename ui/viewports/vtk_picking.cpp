// VtkViewport's picking: vertices, bones and points inside the surface under the cursor; projections.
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

int VtkViewport::pickBone(const QPoint& p, double maxPixels) {
    if (!m_scene->boneActor->GetVisibility() || m_skeletonJoints.rows() == 0) return -1;
    const Eigen::Vector2d q(p.x(), p.y());
    int best = -1;
    double bestDist = maxPixels;
    for (Eigen::Index j = 0; j < m_skeletonJoints.rows(); ++j) {
        const int parent = j < static_cast<Eigen::Index>(m_skeletonParents.size()) ? m_skeletonParents[j] : -1;
        if (parent < 0) continue;
        const QPoint a = pixelOf(m_skeletonJoints.row(parent).transpose());
        const QPoint b = pixelOf(m_skeletonJoints.row(j).transpose());
        const Eigen::Vector2d A(a.x(), a.y()), B(b.x(), b.y());
        const Eigen::Vector2d d = B - A;
        const double len2 = d.squaredNorm();
        const double u = len2 > 0 ? std::clamp((q - A).dot(d) / len2, 0.0, 1.0) : 0.0;
        const double dist = (A + u * d - q).norm();
        if (dist < bestDist) {
            bestDist = dist;
            best = parent;
        }
    }
    return best;
}

// ---- picking -----------------------------------------------------------------------------------

QPoint VtkViewport::pixelOf(const Eigen::Vector3d& x) {
    vtkRenderer* ren = m_scene->renderer;
    ren->SetWorldPoint(x.x(), x.y(), x.z(), 1.0);
    ren->WorldToDisplay();
    double d[3];
    ren->GetDisplayPoint(d);
    const double dpr = devicePixelRatioF() * m_renderScale;
    const int H = std::max(1, static_cast<int>(height() * dpr));
    return QPoint(static_cast<int>(std::lround(d[0] / dpr)), static_cast<int>(std::lround((H - 1 - d[1]) / dpr)));
}

QRect VtkViewport::projectedBounds() {
    const auto& V = m_scene->surface.V;
    if (V.rows() == 0) return {};
    const Eigen::Vector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -(1 << 30), y1 = -(1 << 30);
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
        const QPoint q = pixelOf(p);
        x0 = std::min(x0, q.x()); y0 = std::min(y0, q.y());
        x1 = std::max(x1, q.x()); y1 = std::max(y1, q.y());
    }
    return QRect(QPoint(x0, y0), QPoint(x1, y1)).intersected(rect());
}

int VtkViewport::pickAt(const QPoint& p, bool anyVertex) {
    Scene& s = *m_scene;
    if (!hasSurface()) return -1;
    setInteractiveLod(false);  // cell ids must refer to the full mesh
    const double dpr = devicePixelRatioF();
    const int H = static_cast<int>(height() * dpr);
    const double dx = p.x() * dpr, dy = H - 1 - p.y() * dpr;  // VTK display y is flipped
    vtkCamera* cam = s.renderer->GetActiveCamera();
    Eigen::Vector3d eye;
    cam->GetPosition(eye.data());

    if (anyVertex) {
        if (!s.picker->Pick(dx, dy, 0, s.renderer)) return -1;
        const vtkIdType cell = s.picker->GetCellId();
        if (cell < 0 || cell >= s.surface.F.rows()) return -1;
        Eigen::Vector3d hit;
        s.picker->GetPickPosition(hit.data());
        int best = -1;
        double bestD = 1e300;
        for (int k = 0; k < 3; ++k) {
            const int v = s.surface.F(cell, k);
            const double d = (s.surface.V.row(v).transpose() - hit).squaredNorm();
            if (d < bestD) bestD = d, best = v;
        }
        return best >= 0 ? s.surface.weldedOf[best] : -1;
    }

    // Nearest candidate on screen among those not hidden behind the surface.
    const double radius = 0.006 * meshScale();
    const double tolerance = 14.0;  // pixels
    std::vector<std::pair<double, int>> near;
    for (int c : m_candidates) {
        const QPoint q = pixelOf(weldedPosition(c));
        const double d = std::hypot(q.x() - p.x(), q.y() - p.y());
        if (d <= tolerance) near.emplace_back(d, c);
    }
    std::sort(near.begin(), near.end());
    for (const auto& [d, c] : near) {
        const Eigen::Vector3d x = weldedPosition(c);
        const QPoint q = pixelOf(x);
        const double qx = q.x() * dpr, qy = H - 1 - q.y() * dpr;
        if (s.picker->Pick(qx, qy, 0, s.renderer)) {
            Eigen::Vector3d hit;
            s.picker->GetPickPosition(hit.data());
            if ((x - eye).norm() > (hit - eye).norm() + 3 * radius) continue;  // occluded
        }
        return c;
    }
    return -1;
}

std::optional<Eigen::Vector3d> VtkViewport::pickInside(const QPoint& p) {
    Scene& s = *m_scene;
    if (!hasSurface()) return std::nullopt;
    // The view ray through the pixel: its points on the near and the far clipping plane.
    vtkRenderer* ren = s.renderer;
    const double dpr = devicePixelRatioF() * m_renderScale;
    const int H = std::max(1, static_cast<int>(height() * dpr));
    const double dx = p.x() * dpr, dy = H - 1 - p.y() * dpr;
    Eigen::Vector3d ends[2];
    for (int k = 0; k < 2; ++k) {
        ren->SetDisplayPoint(dx, dy, k);
        ren->DisplayToWorld();
        double w[4];
        ren->GetWorldPoint(w);
        if (w[3] == 0) return std::nullopt;
        ends[k] = Eigen::Vector3d(w[0], w[1], w[2]) / w[3];
    }
    TriMesh mesh;
    mesh.V = s.surface.V;
    mesh.F = s.surface.F;
    return insideMidpoint(mesh, ends[0], ends[1] - ends[0]);
}

}  // namespace rt::ui
