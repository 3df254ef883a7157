// VtkViewport's camera: view directions, linked cameras, orbit, zoom, centring and framing.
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

// ---- camera ------------------------------------------------------------------------------------

void VtkViewport::resetView() { setViewDirection(ViewDirection::Front); }

void VtkViewport::setViewDirection(ViewDirection d) {
    Scene& s = *m_scene;
    vtkCamera* cam = s.renderer->GetActiveCamera();
    cam->SetFocalPoint(0, 0, 0);
    switch (d) {
        case ViewDirection::Front: cam->SetPosition(0, 0, 1); cam->SetViewUp(0, 1, 0); break;
        case ViewDirection::Side: cam->SetPosition(1, 0, 0); cam->SetViewUp(0, 1, 0); break;
        case ViewDirection::Top: cam->SetPosition(0, 1, 0); cam->SetViewUp(0, 0, -1); break;
    }
    s.renderer->ResetCamera();
    markNeedsRender();
    if (m_linked) m_linked->markNeedsRender();
    emit cameraChanged();
}

void VtkViewport::linkCamera(VtkViewport* other) {
    Scene& s = *m_scene;
    if (other == m_linked) return;
    if (m_linked) {
        // Unlink: both keep a copy of the shared camera.
        VtkViewport* old = m_linked;
        m_linked = nullptr;
        old->m_linked = nullptr;
        vtkNew<vtkCamera> own;
        own->DeepCopy(s.renderer->GetActiveCamera());
        old->m_scene->renderer->SetActiveCamera(own);
        old->m_scene->overlay->SetActiveCamera(own);
        old->markNeedsRender();
    }
    if (other) {
        if (other->m_linked) other->linkCamera(nullptr);
        m_linked = other;
        other->m_linked = this;
        vtkCamera* cam = s.renderer->GetActiveCamera();
        other->m_scene->renderer->SetActiveCamera(cam);
        other->m_scene->overlay->SetActiveCamera(cam);
        other->m_scene->renderer->ResetCameraClippingRange();
        other->markNeedsRender();
    }
    markNeedsRender();
}

void VtkViewport::orbit(double azimuthDeg, double elevationDeg) {
    vtkCamera* cam = m_scene->renderer->GetActiveCamera();
    cam->Azimuth(azimuthDeg);
    cam->Elevation(elevationDeg);
    cam->OrthogonalizeViewUp();
    m_scene->renderer->ResetCameraClippingRange();
    markNeedsRender();
    if (m_linked) m_linked->markNeedsRender();
    emit cameraChanged();
}

void VtkViewport::zoom(double factor) {
    m_scene->renderer->GetActiveCamera()->Dolly(factor);
    m_scene->renderer->ResetCameraClippingRange();
    markNeedsRender();
    if (m_linked) m_linked->markNeedsRender();
    emit cameraChanged();
}

void VtkViewport::centerOn(const Eigen::Vector3d& x) {
    vtkCamera* cam = m_scene->renderer->GetActiveCamera();
    double f[3], p[3];
    cam->GetFocalPoint(f);
    cam->GetPosition(p);
    cam->SetFocalPoint(x.x(), x.y(), x.z());
    cam->SetPosition(p[0] + x.x() - f[0], p[1] + x.y() - f[1], p[2] + x.z() - f[2]);
    m_scene->renderer->ResetCameraClippingRange();
    markNeedsRender();
    if (m_linked) m_linked->markNeedsRender();
    emit cameraChanged();
}

void VtkViewport::frame(const Eigen::Vector3d& center, double radius) {
    vtkCamera* cam = m_scene->renderer->GetActiveCamera();
    double f[3], p[3];
    cam->GetFocalPoint(f);
    cam->GetPosition(p);
    Eigen::Vector3d dir(p[0] - f[0], p[1] - f[1], p[2] - f[2]);
    if (dir.norm() < 1e-12) dir = Eigen::Vector3d::UnitZ();
    const double halfAngle = 0.5 * cam->GetViewAngle() * M_PI / 180.0;
    const double distance = std::max(radius, 1e-6) / std::sin(halfAngle);
    const Eigen::Vector3d eye = center + dir.normalized() * distance;
    cam->SetFocalPoint(center.x(), center.y(), center.z());
    cam->SetPosition(eye.x(), eye.y(), eye.z());
    m_scene->renderer->ResetCameraClippingRange();
    markNeedsRender();
    if (m_linked) m_linked->markNeedsRender();
    emit cameraChanged();
}

void VtkViewport::frameAll() {
    const auto& V = m_scene->surface.V;
    if (V.rows() == 0) return;
    frame(0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff()).transpose(), 0.5 * meshScale());
}

double VtkViewport::cameraDistance() const { return m_scene->renderer->GetActiveCamera()->GetDistance(); }

Eigen::Vector3d VtkViewport::focalPoint() const {
    double f[3];
    m_scene->renderer->GetActiveCamera()->GetFocalPoint(f);
    return {f[0], f[1], f[2]};
}

}  // namespace rt::ui
