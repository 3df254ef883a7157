// VtkViewport's input: mouse, wheel, keys and dropped files.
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

// ---- events ------------------------------------------------------------------------------------

void VtkViewport::forwardMouse(QMouseEvent* e, unsigned long vtkEvent) {
    auto* iren = m_scene->interactor.Get();
    const double dpr = devicePixelRatioF() * m_renderScale;
    const QPointF pos = e->position();
    iren->SetEventInformationFlipY(static_cast<int>(pos.x() * dpr), static_cast<int>(pos.y() * dpr),
                                   (e->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                   (e->modifiers() & Qt::ShiftModifier) ? 1 : 0, 0,
                                   e->type() == QEvent::MouseButtonDblClick ? 1 : 0);
    iren->SetAltKey((e->modifiers() & Qt::AltModifier) ? 1 : 0);
    iren->InvokeEvent(vtkEvent, e);
}

void VtkViewport::mousePressEvent(QMouseEvent* e) {
    if (m_paintMode && e->button() == Qt::LeftButton) {  // the weight brush: no orbit, no pick
        m_painting = true;
        emit paintStroke(0, pickAt(e->position().toPoint(), true));
        return;
    }
    m_pressPos = e->position().toPoint();
    m_pressed = true;
    m_dragged = false;
    m_fullDetailTimer.stop();
    setInteractiveLod(true);
    if (m_linked) {
        m_linked->m_fullDetailTimer.stop();
        m_linked->setInteractiveLod(true);
    }
    unsigned long ev = vtkCommand::LeftButtonPressEvent;
    if (e->button() == Qt::MiddleButton) ev = vtkCommand::MiddleButtonPressEvent;
    if (e->button() == Qt::RightButton) ev = vtkCommand::RightButtonPressEvent;
    // Ctrl+left would spin in VTK's trackball style; here Ctrl marks a vertex pick, so rotate instead.
    forwardMouse(e, ev);
}

void VtkViewport::mouseMoveEvent(QMouseEvent* e) {
    if (m_painting) {
        emit paintStroke(1, pickAt(e->position().toPoint(), true));
        return;
    }
    if (m_pressed && (e->position().toPoint() - m_pressPos).manhattanLength() > 3) m_dragged = true;
    forwardMouse(e, vtkCommand::MouseMoveEvent);
    if (m_pressed) markNeedsRender();  // the style moved the camera; paintGL renders it
    if (m_pressed && m_linked) {
        m_linked->markNeedsRender();
    }
    if (m_pressed) emit cameraChanged();
}

void VtkViewport::mouseReleaseEvent(QMouseEvent* e) {
    if (m_painting) {
        m_painting = false;
        emit paintStroke(2, -1);
        return;
    }
    unsigned long ev = vtkCommand::LeftButtonReleaseEvent;
    if (e->button() == Qt::MiddleButton) ev = vtkCommand::MiddleButtonReleaseEvent;
    if (e->button() == Qt::RightButton) ev = vtkCommand::RightButtonReleaseEvent;
    forwardMouse(e, ev);
    m_pressed = false;
    if (!m_dragged && e->button() == Qt::LeftButton) {
        if ((e->modifiers() & Qt::ShiftModifier) && (e->modifiers() & Qt::ControlModifier)) {  // the point inside
            setInteractiveLod(false);
            if (m_linked) m_linked->setInteractiveLod(false);
            markNeedsRender();
            if (const auto x = pickInside(e->position().toPoint())) emit insidePicked(*x);
            return;
        }
        if (e->modifiers() & Qt::ShiftModifier) {  // Shift+click: a bone of the skeleton overlay
            setInteractiveLod(false);  // a click is no camera move: back to full detail at once
            if (m_linked) m_linked->setInteractiveLod(false);
            markNeedsRender();
            const int joint = pickBone(e->position().toPoint());
            if (joint >= 0) emit bonePicked(joint);
            return;
        }
        const bool anyVertex = e->modifiers() & Qt::ControlModifier;
        const int v = pickAt(e->position().toPoint(), anyVertex);
        if (m_linked) m_linked->setInteractiveLod(false);
        markNeedsRender();
        if (v >= 0) emit vertexPicked(v, e->modifiers());
        return;
    }
    scheduleFullDetail();
    if (m_linked) m_linked->scheduleFullDetail();
}

void VtkViewport::wheelEvent(QWheelEvent* e) {
    m_fullDetailTimer.stop();
    setInteractiveLod(true);
    if (m_linked) m_linked->setInteractiveLod(true);
    const double steps = e->angleDelta().y() / 120.0;
    if (steps != 0) zoom(std::pow(1.1, steps));
    scheduleFullDetail();
    if (m_linked) m_linked->scheduleFullDetail();
    e->accept();
}

void VtkViewport::keyPressEvent(QKeyEvent* e) {
    const bool shift = e->modifiers() & Qt::ShiftModifier;
    auto interactive = [this](auto&& f) {
        m_fullDetailTimer.stop();
        setInteractiveLod(true);
        if (m_linked) m_linked->setInteractiveLod(true);
        f();
        scheduleFullDetail();
        if (m_linked) m_linked->scheduleFullDetail();
    };
    auto pan = [this](double rx, double ry) {
        vtkCamera* cam = m_scene->renderer->GetActiveCamera();
        Eigen::Vector3d pos, fp, up;
        cam->GetPosition(pos.data());
        cam->GetFocalPoint(fp.data());
        cam->GetViewUp(up.data());
        const Eigen::Vector3d dir = (fp - pos).normalized();
        const Eigen::Vector3d right = dir.cross(up).normalized();
        const double dist = (fp - pos).norm() * 0.05;
        const Eigen::Vector3d delta = (right * rx + up * ry) * dist;
        const Eigen::Vector3d np = pos + delta, nf = fp + delta;
        cam->SetPosition(np.data());
        cam->SetFocalPoint(nf.data());
        markNeedsRender();
        if (m_linked) m_linked->markNeedsRender();
    };
    switch (e->key()) {
        case Qt::Key_Left: interactive([&] { shift ? pan(-1, 0) : orbit(-10, 0); }); break;
        case Qt::Key_Right: interactive([&] { shift ? pan(1, 0) : orbit(10, 0); }); break;
        case Qt::Key_Up: interactive([&] { shift ? pan(0, 1) : orbit(0, 10); }); break;
        case Qt::Key_Down: interactive([&] { shift ? pan(0, -1) : orbit(0, -10); }); break;
        case Qt::Key_Plus:
        case Qt::Key_Equal: interactive([&] { zoom(1.15); }); break;
        case Qt::Key_Minus: interactive([&] { zoom(1.0 / 1.15); }); break;
        case Qt::Key_R: resetView(); break;
        case Qt::Key_F: setViewDirection(ViewDirection::Front); break;
        case Qt::Key_S: setViewDirection(ViewDirection::Side); break;
        case Qt::Key_T: setViewDirection(ViewDirection::Top); break;
        case Qt::Key_W: setWireframe(!m_wireframe); break;
        default: QWidget::keyPressEvent(e); return;
    }
    e->accept();
}

void VtkViewport::enterEvent(QEnterEvent* e) {
    m_scene->interactor->InvokeEvent(vtkCommand::EnterEvent, e);
    QWidget::enterEvent(e);
}

void VtkViewport::leaveEvent(QEvent* e) {
    m_scene->interactor->InvokeEvent(vtkCommand::LeaveEvent, e);
    QWidget::leaveEvent(e);
}

void VtkViewport::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void VtkViewport::dropEvent(QDropEvent* e) {
    QStringList paths;
    for (const QUrl& u : e->mimeData()->urls())
        if (u.isLocalFile()) paths << u.toLocalFile();
    if (!paths.isEmpty()) {
        e->acceptProposedAction();
        emit filesDropped(paths);
    }
}

}  // namespace rt::ui
