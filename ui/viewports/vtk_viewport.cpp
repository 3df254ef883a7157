// vtk_glew.h must come before any Qt OpenGL header (they hide GLEW's macros).
#include <vtk_glew.h>

#include "ui/viewports/vtk_viewport.h"
#include "core/mesh/tri_mesh.h"

#include <Eigen/Geometry>

#include <vtkActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellPicker.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkGlyph3DMapper.h>
#include <vtkImageReader2.h>
#include <vtkImageReader2Factory.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkQuadricDecimation.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkStaticPointLocator.h>
#include <vtkTextProperty.h>
#include <vtkTexture.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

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

namespace {

// Above this many triangles the view keeps decimated stand-ins for camera interaction: a ladder of
// ever coarser meshes, each decimated from the previous one. llvmpipe's cost is per triangle (vertex
// processing and binning run on the calling thread), so the triangle count is what the ladder trades.
constexpr int kLodThreshold = 20000;
constexpr std::array<int, VtkViewport::kMaxLodLevels> kLodTriangles = {12000, 5000, 2000, 800};
// Fraction of the resolution while the camera moves (0.4: 16 % of the pixels; measured in docs/performance.md).
constexpr double kInteractionRenderScale = 0.4;
// Interaction frame budget (render start to swap), below the 33 ms a fluid orbit needs: frames over
// it step down the ladder, frames far under it step back up (docs/performance.md, "Viewport").
constexpr double kDefaultInteractionBudgetMs = 25.0;

QColor clusterColor(int c) {
    // Golden-angle hues: neighbouring cluster indices get clearly different colours.
    const double h = std::fmod(c * 0.618033988749895, 1.0);
    return QColor::fromHsvF(h, 0.55, 0.95);
}

vtkSmartPointer<vtkPoints> toPoints(const Eigen::MatrixX3d& V) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetDataTypeToFloat();
    pts->SetNumberOfPoints(V.rows());
    for (Eigen::Index i = 0; i < V.rows(); ++i) pts->SetPoint(i, V(i, 0), V(i, 1), V(i, 2));
    return pts;
}

}  // namespace

struct VtkViewport::Scene {
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    vtkNew<vtkGenericRenderWindowInteractor> interactor;
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkRenderer> overlay;  // layer 1: skeleton and labels, drawn over the mesh

    ViewportSurface surface;
    vtkNew<vtkPolyData> mesh;
    vtkNew<vtkPolyDataMapper> meshMapper;
    vtkNew<vtkActor> meshActor;
    vtkSmartPointer<vtkTexture> texture;
    struct LodLevel {
        vtkSmartPointer<vtkPolyData> mesh;
        vtkNew<vtkPolyDataMapper> mapper;
        vtkNew<vtkActor> actor;
        // Posing the stand-in like the surface: each of its points moves as its nearest bind vertex does.
        std::vector<int> nearest;      // stand-in point → displayed vertex
        std::vector<float> bindPoints; // #points×3 at the bind pose
        std::vector<int> faces;        // #triangles×3
        vtkSmartPointer<vtkFloatArray> normals;
    };
    std::array<LodLevel, kMaxLodLevels> lods;  // finest first
    int lodCount = 0;                          // levels computed for the current mesh
    bool lodStale = false;  // positions changed since the stand-ins were computed (never now: they are posed too)
    std::vector<float> bind;  // #n×3 displayed positions at setSurface (what the stand-ins were made from)
    vtkSmartPointer<vtkFloatArray> normals;  // the surface's, rewritten in place per pose
    std::vector<float> normalSum;            // per welded vertex, reused

    vtkNew<vtkSphereSource> sphere;
    vtkNew<vtkPolyData> candidatePoints;
    vtkNew<vtkGlyph3DMapper> candidateMapper;
    vtkNew<vtkActor> candidateActor;
    vtkNew<vtkPolyData> markerPoints;
    vtkNew<vtkGlyph3DMapper> markerMapper;
    vtkNew<vtkActor> markerActor;
    std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> labels;

    vtkNew<vtkPolyData> bones;
    vtkNew<vtkTubeFilter> boneTubes;
    vtkNew<vtkPolyDataMapper> boneMapper;
    vtkNew<vtkActor> boneActor;
    vtkNew<vtkGlyph3DMapper> jointMapper;
    vtkNew<vtkActor> jointActor;
    vtkNew<vtkSphereSource> highlightSphere;
    vtkNew<vtkPolyDataMapper> highlightMapper;
    vtkNew<vtkActor> highlightActor;

    vtkNew<vtkLookupTable> heatTable;
    vtkNew<vtkScalarBarActor> heatBar;
    vtkNew<vtkCellPicker> picker;
};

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

// ---- scene content ----------------------------------------------------------------------------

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

    s.texture = nullptr;
    if (!surface.texturePath.isEmpty() && QFileInfo::exists(surface.texturePath)) {
        vtkNew<vtkImageReader2Factory> factory;
        vtkSmartPointer<vtkImageReader2> reader;
        reader.TakeReference(factory->CreateImageReader2(surface.texturePath.toLocal8Bit().constData()));
        if (reader) {
            reader->SetFileName(surface.texturePath.toLocal8Bit().constData());
            reader->Update();
            s.texture = vtkSmartPointer<vtkTexture>::New();
            s.texture->SetInputConnection(reader->GetOutputPort());
            s.texture->InterpolateOn();
            s.texture->MipmapOn();
        }
    }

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
        struct Level {
            vtkSmartPointer<vtkPolyData> mesh;
            std::vector<int> nearest, faces;
            std::vector<float> bindPoints;
        };
        using Levels = std::vector<Level>;
        auto future = QtConcurrent::run([plain]() -> Levels {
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
                Level l;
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
        });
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
    setInteractiveLod(false);
    rebuildColors();
    resetView();
    emit colorModesChanged();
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
    Scene& s = *m_scene;
    vtkNew<vtkPoints> pts;
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetNumberOfComponents(3);
    colors->SetName("color");
    for (size_t i = 0; i < m_candidates.size(); ++i) {
        const Eigen::Vector3d p = weldedPosition(m_candidates[i]);
        pts->InsertNextPoint(p.x(), p.y(), p.z());
        const QColor c = m_clusters.empty() ? QColor(250, 215, 60) : clusterColor(static_cast<int>(i));
        colors->InsertNextTuple3(c.red(), c.green(), c.blue());
    }
    s.candidatePoints->Initialize();
    s.candidatePoints->SetPoints(pts);
    s.candidatePoints->GetPointData()->SetScalars(colors);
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
    vtkNew<vtkPoints> pts;
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetNumberOfComponents(3);
    colors->SetName("color");
    vtkNew<vtkFloatArray> scale;
    scale->SetName("scale");
    const double r = 0.009 * meshScale();
    for (const auto& m : m_markers) {
        if (m.vertex < 0 || m.vertex >= s.surface.weldedV.rows()) continue;
        const Eigen::Vector3d p = weldedPosition(m.vertex);
        pts->InsertNextPoint(p.x(), p.y(), p.z());
        const QColor c = m.selected ? m.color.lighter(140) : m.color;
        colors->InsertNextTuple3(c.red(), c.green(), c.blue());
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
    s.markerPoints->SetPoints(pts);
    s.markerPoints->GetPointData()->AddArray(colors);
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
