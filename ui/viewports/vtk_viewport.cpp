// VtkViewport as the GL host: the native OpenGL window VTK renders into, the render window's
// set-up and callbacks, painting and grabbing frames. The rest of the class: vtk_surface.cpp (surface,
// stand-ins, level of detail), vtk_overlays.cpp, vtk_camera.cpp, vtk_picking.cpp, vtk_input.cpp.
#include <vtk_glew.h>

#include "ui/viewports/vtk_scene.h"

#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>

#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileInfo>
#include <QMimeData>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLWindow>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QCoreApplication>
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <QOpenGLFunctions>
#include <QUrl>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace rt::ui {

/// The native OpenGL window the view renders into. It paints straight into its own default framebuffer
/// and swaps only itself; everything else (input, focus, drops) belongs to the VtkViewport widget.
class VtkViewport::GlWindow : public QOpenGLWindow {
public:
    explicit GlWindow(VtkViewport* owner) : QOpenGLWindow(QOpenGLWindow::NoPartialUpdate), m_owner(owner) {
        // Keyboard focus stays with the widget (so keys and the main window's shortcuts work).
        setFlag(Qt::WindowDoesNotAcceptFocus);
    }

protected:
    void initializeGL() override { m_owner->initializeGL(); }
    void paintGL() override { m_owner->paintGL(); }
    void resizeGL(int w, int h) override { m_owner->resizeGL(w, h); }
    // The window fills the widget at (0, 0): event positions are the widget's own.
    void mousePressEvent(QMouseEvent* e) override {
        m_owner->setFocus(Qt::MouseFocusReason);
        m_owner->mousePressEvent(e);
    }
    void mouseReleaseEvent(QMouseEvent* e) override { m_owner->mouseReleaseEvent(e); }
    void mouseMoveEvent(QMouseEvent* e) override { m_owner->mouseMoveEvent(e); }
    // A plain QWindow gets the second click of a double click as a press too: nothing more to do.
    void mouseDoubleClickEvent(QMouseEvent* e) override { e->accept(); }
    void wheelEvent(QWheelEvent* e) override { m_owner->wheelEvent(e); }
    void keyPressEvent(QKeyEvent* e) override { m_owner->keyPressEvent(e); }
    bool event(QEvent* e) override {
        if (e->type() == QEvent::Enter) m_owner->enterEvent(static_cast<QEnterEvent*>(e));
        if (e->type() == QEvent::Leave) m_owner->leaveEvent(e);
        return QOpenGLWindow::event(e);
    }

private:
    VtkViewport* m_owner;
};

VtkViewport::VtkViewport(QWidget* parent) : QWidget(parent), m_scene(std::make_unique<Scene>()) {
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setAcceptDrops(true);
    setMinimumSize(200, 150);
    m_window = new GlWindow(this);
    QWidget* container = QWidget::createWindowContainer(m_window, this);
    container->setFocusPolicy(Qt::NoFocus);
    container->setAcceptDrops(false);  // drops find this widget (the nearest parent that accepts them)
    auto* lay = new QVBoxLayout(this);
    lay->setContentsMargins(0, 0, 0, 0);
    lay->addWidget(container);
    connect(m_window, &QOpenGLWindow::frameSwapped, this, &VtkViewport::frameSwapped);
    installGlCallbacks();
    buildActors();
    Scene& s = *m_scene;

    s.picker->SetTolerance(0.0005);
    s.picker->PickFromListOn();
    s.picker->AddPickList(s.meshActor);

    m_fullDetailTimer.setSingleShot(true);
    m_fullDetailTimer.setInterval(250);
    connect(&m_fullDetailTimer, &QTimer::timeout, this, [this] {
        if (m_pressed || (m_linked && m_linked->m_pressed) || m_playback) return;  // still dragging or playing
        setInteractiveLod(false);
        requestFrame();
    });
}

void VtkViewport::installGlCallbacks() {
    Scene& s = *m_scene;

    s.window->SetReadyForRendering(false);  // before Initialize(), which renders
    s.window->SetFrameBlitModeToNoBlit();
    // Still frames are anti-aliased (multisampled render target); while the camera moves the
    // multisampling is off: on llvmpipe 8× samples cost 2-3× the frame (docs/performance.md).
    m_stillMultiSamples = s.window->GetMultiSamples();
    s.window->SetMultiSamples(m_stillMultiSamples);
    s.window->SetNumberOfLayers(2);
    s.window->AddRenderer(s.renderer);
    s.window->AddRenderer(s.overlay);
    s.overlay->SetLayer(1);
    s.overlay->InteractiveOff();
    s.overlay->SetActiveCamera(s.renderer->GetActiveCamera());
    s.window->SetInteractor(s.interactor);
    s.interactor->SetRenderWindow(s.window);
    s.interactor->Initialize();
    // The interactor style would render on every mouse move, also when Qt presents only one frame of
    // several moves; instead a camera change marks the view and paintGL renders once per shown frame.
    s.interactor->EnableRenderOff();
    s.interactor->SetInteractorStyle(s.style);
    s.style->SetDefaultRenderer(s.renderer);

    auto makeCurrent = vtkSmartPointer<vtkCallbackCommand>::New();
    makeCurrent->SetClientData(this);
    makeCurrent->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        auto* v = static_cast<VtkViewport*>(self);
        // The trap: QOpenGLWindow::makeCurrent() would also bind Qt's framebuffer behind VTK's back.
        if (v->context() && v->m_surface) v->context()->makeCurrent(v->m_surface);
    });
    s.window->AddObserver(vtkCommand::WindowMakeCurrentEvent, makeCurrent);
    auto isCurrent = vtkSmartPointer<vtkCallbackCommand>::New();
    isCurrent->SetClientData(this);
    isCurrent->SetCallback([](vtkObject*, unsigned long, void* self, void* call) {
        auto* v = static_cast<VtkViewport*>(self);
        QOpenGLContext* cur = QOpenGLContext::currentContext();
        *static_cast<bool*>(call) = cur && cur == v->context() && cur->surface() == v->m_surface;
    });
    s.window->AddObserver(vtkCommand::WindowIsCurrentEvent, isCurrent);
    auto frame = vtkSmartPointer<vtkCallbackCommand>::New();
    frame->SetClientData(this);
    frame->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        auto* v = static_cast<VtkViewport*>(self);
        v->m_needsRender = false;
        if (!v->m_inPaint) v->requestFrame();
    });
    s.window->AddObserver(vtkCommand::WindowFrameEvent, frame);
    // Interaction frame time: from the first render of a frame to Qt's swap of the window.
    auto renderStart = vtkSmartPointer<vtkCallbackCommand>::New();
    renderStart->SetClientData(this);
    renderStart->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        auto* v = static_cast<VtkViewport*>(self);
        if (v->m_interactive && !v->m_frameClock.isValid()) v->m_frameClock.start();
    });
    s.window->AddObserver(vtkCommand::StartEvent, renderStart);
    connect(m_window, &QOpenGLWindow::frameSwapped, this, [this] {
        if (!m_frameClock.isValid()) return;
        const double ms = m_frameClock.nsecsElapsed() / 1e6;
        m_frameClock.invalidate();
        if (m_interactive) adaptInteraction(ms);
    });
    m_interactionBudgetMs = kDefaultInteractionBudgetMs;
}

void VtkViewport::buildActors() {
    Scene& s = *m_scene;
    s.renderer->SetBackground(m_background.redF(), m_background.greenF(), m_background.blueF());
    s.meshMapper->SetInputData(s.mesh);
    s.meshActor->SetMapper(s.meshMapper);
    s.meshActor->GetProperty()->SetColor(0.82, 0.80, 0.76);
    s.meshActor->GetProperty()->SetSpecular(0.15);
    s.meshActor->GetProperty()->SetSpecularPower(20);
    s.renderer->AddActor(s.meshActor);
    for (auto& l : s.lods) {
        l.actor->SetMapper(l.mapper);
        l.actor->GetProperty()->SetColor(0.82, 0.80, 0.76);
        l.actor->SetVisibility(false);
        l.actor->PickableOff();
        s.renderer->AddActor(l.actor);
    }

    s.sphere->SetThetaResolution(12);
    s.sphere->SetPhiResolution(8);
    s.sphere->SetRadius(1.0);
    s.candidateMapper->SetSourceConnection(s.sphere->GetOutputPort());
    s.candidateMapper->SetInputData(s.candidatePoints);
    s.candidateMapper->SetScaleModeToNoDataScaling();
    s.candidateMapper->SetColorModeToDirectScalars();
    s.candidateActor->SetMapper(s.candidateMapper);
    s.candidateActor->PickableOff();
    s.renderer->AddActor(s.candidateActor);
    s.markerMapper->SetSourceConnection(s.sphere->GetOutputPort());
    s.markerMapper->SetInputData(s.markerPoints);
    s.markerMapper->SetScaleModeToScaleByMagnitude();
    s.markerMapper->SetScaleArray("scale");
    s.markerMapper->SetColorModeToDirectScalars();
    s.markerMapper->SetScalarModeToUsePointFieldData();
    s.markerMapper->SelectColorArray("color");
    s.markerActor->SetMapper(s.markerMapper);
    s.markerActor->PickableOff();
    s.renderer->AddActor(s.markerActor);

    s.boneTubes->SetInputData(s.bones);
    s.boneTubes->SetNumberOfSides(6);
    s.boneMapper->SetInputConnection(s.boneTubes->GetOutputPort());
    s.boneActor->SetMapper(s.boneMapper);
    s.boneActor->GetProperty()->SetColor(1.0, 0.62, 0.15);
    s.jointMapper->SetSourceConnection(s.sphere->GetOutputPort());
    s.jointMapper->SetInputData(s.bones);
    s.jointMapper->SetScaleModeToNoDataScaling();
    s.jointMapper->ScalarVisibilityOff();
    s.jointActor->SetMapper(s.jointMapper);
    s.jointActor->GetProperty()->SetColor(1.0, 0.85, 0.3);
    s.boneActor->SetVisibility(false);
    s.jointActor->SetVisibility(false);
    s.overlay->AddActor(s.boneActor);
    s.overlay->AddActor(s.jointActor);
    s.highlightSphere->SetThetaResolution(16);
    s.highlightSphere->SetPhiResolution(12);
    s.highlightMapper->SetInputConnection(s.highlightSphere->GetOutputPort());
    s.highlightActor->SetMapper(s.highlightMapper);
    s.highlightActor->GetProperty()->SetColor(0.2, 0.9, 1.0);
    s.highlightActor->PickableOff();
    s.highlightActor->SetVisibility(false);
    s.overlay->AddActor(s.highlightActor);

    s.heatTable->SetHueRange(0.667, 0.0);  // blue (low) to red (high)
    s.heatTable->SetNumberOfTableValues(256);
    s.heatTable->Build();
    s.heatBar->SetLookupTable(s.heatTable);
    s.heatBar->SetNumberOfLabels(3);
    s.heatBar->SetMaximumWidthInPixels(70);
    s.heatBar->SetMaximumHeightInPixels(260);
    s.heatBar->SetVisibility(false);
    s.renderer->AddViewProp(s.heatBar);
}

VtkViewport::~VtkViewport() {
    // Disconnect first, or the context's destruction would call into a half-destroyed widget.
    disconnect(m_ctxConnection);
    if (m_linked) m_linked->m_linked = nullptr;
    makeCurrent();
    m_scene->window->Finalize();
    m_scene->window->SetReadyForRendering(false);
    doneCurrent();
}

QOpenGLContext* VtkViewport::context() const { return m_window->context(); }

void VtkViewport::makeCurrent() { m_window->makeCurrent(); }

void VtkViewport::doneCurrent() { m_window->doneCurrent(); }

QWindow* VtkViewport::nativeWindow() const { return m_window; }

void VtkViewport::requestFrame() { m_window->update(); }

void VtkViewport::initializeGL() {
    Scene& s = *m_scene;
    m_surface = m_window;
    if (auto* st = s.window->GetState()) {
        st->Reset();
        st->vtkglDepthFunc(GL_LEQUAL);
    }
    s.window->SetForceMaximumHardwareLineWidth(1);
    s.window->SetReadyForRendering(true);
    s.window->SetOwnContext(false);
    s.window->OpenGLInitContext();
    m_ctxConnection = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        m_scene->window->Finalize();
        m_scene->window->SetReadyForRendering(false);
    });
    markNeedsRender();
}

void VtkViewport::resizeGL(int w, int h) {
    const double dpr = devicePixelRatioF();
    m_scene->window->SetScreenSize(static_cast<int>(w * dpr), static_cast<int>(h * dpr));
    applyRenderSize();
}

void VtkViewport::applyRenderSize() {
    const double f = devicePixelRatioF() * m_renderScale;
    m_scene->interactor->UpdateSize(std::max(1, static_cast<int>(width() * f)), std::max(1, static_cast<int>(height() * f)));
    markNeedsRender();
}

void VtkViewport::paintGL() {
    Scene& s = *m_scene;
    if (!s.window->GetReadyForRendering()) return;
    const auto paintStart = std::chrono::steady_clock::now();
    m_inPaint = true;
    vtkOpenGLState* st = s.window->GetState();
    st->Reset();
    st->Push();
    st->vtkglDepthFunc(GL_LEQUAL);
    if (m_needsRender) {
        const auto t0 = std::chrono::steady_clock::now();
        s.window->Render();
        m_lastVtkMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    makeCurrent();  // the window's own framebuffer for the blit
    QOpenGLExtraFunctions* f = context()->extraFunctions();
    const GLuint fbo = m_window->defaultFramebufferObject();
    f->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    const GLenum buf = fbo ? GL_COLOR_ATTACHMENT0 : GL_BACK_LEFT;
    f->glDrawBuffers(1, &buf);
    if (f->glIsEnabled(GL_SCISSOR_TEST)) f->glDisable(GL_SCISSOR_TEST);
    int last[2] = {0, 0};
    s.window->GetRenderFramebuffer()->GetLastSize(last);
    const double dpr = devicePixelRatioF();
    const int W = static_cast<int>(width() * dpr), H = static_cast<int>(height() * dpr);
    s.window->BlitDisplayFramebuffer(0, 0, 0, last[0], last[1], 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    // VTK leaves alpha as rendered; make the frame opaque (grabs and any compositor use it).
    f->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    f->glClearColor(0, 0, 0, 1);
    f->glClear(GL_COLOR_BUFFER_BIT);
    f->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    st->Pop();
    m_inPaint = false;
    ++m_paintCount;
    m_lastPaintMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - paintStart).count();
}

void VtkViewport::markNeedsRender() {
    m_needsRender = true;
    requestFrame();
}

double VtkViewport::renderNow() {
    markNeedsRender();
    const auto t0 = std::chrono::steady_clock::now();
    const quint64 before = m_paintCount;
    if (m_window->isExposed()) {
        QEvent paint(QEvent::UpdateRequest);  // QPaintDeviceWindow paints and swaps at once
        QCoreApplication::sendEvent(m_window, &paint);
    }
    // Not exposed yet (just shown): wait for the first frame.
    for (int i = 0; i < 200 && m_paintCount == before && isVisible(); ++i) QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    if (context()) {
        makeCurrent();
        context()->functions()->glFinish();
        doneCurrent();
    }
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

QImage VtkViewport::grabFramebuffer() {
    if (!context() || !m_window->isExposed()) return {};
    // Render into the back buffer and read it back before any swap (what the next frame would show).
    m_needsRender = true;
    paintGL();
    QImage img = m_window->grabFramebuffer();
    requestFrame();  // and show it
    return img;
}

}  // namespace rt::ui
