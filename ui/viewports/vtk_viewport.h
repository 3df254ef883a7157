#pragma once
// A VTK 9.1 render window hosted in a native Qt 6 OpenGL window inside a widget (see docs/architecture.md,
// "Viewports").
// VTK types stay out of this header: the scene lives in a private implementation.
#include <Eigen/Core>
#include <QColor>
#include <QElapsedTimer>
#include <QImage>
#include <QWidget>
#include <QSurface>
#include <QString>
#include <QTimer>
#include <memory>
#include <optional>
#include <vector>

namespace rt::ui {

/// What one viewport shows: a surface (the character's meshes concatenated, so UVs survive), with a map
/// from each displayed vertex to the welded vertex all markers and fields are expressed in.
struct ViewportSurface {
    Eigen::MatrixX3d V;            ///< #n×3 displayed positions
    Eigen::MatrixX3i F;            ///< #f×3 triangles into V
    Eigen::MatrixX2d UV;           ///< #n×2 (glTF convention, origin top-left) or empty
    QString texturePath;           ///< base colour texture (absolute); used only if it exists
    std::vector<int> weldedOf;     ///< #n: welded vertex of each displayed vertex (empty = identity)
    Eigen::MatrixX3d weldedV;      ///< #w×3 welded positions (what candidates and markers refer to)
};

/// A marker to draw: a welded vertex with a pair number and colour.
struct ViewportMarker {
    int vertex = -1;
    int number = 0;  ///< shown as a label (1-based pair number)
    QColor color;
    bool selected = false;
};

/// A widget hosting a native OpenGL child window (QOpenGLWindow in a window container) that owns a
/// vtkGenericOpenGLRenderWindow + vtkGenericRenderWindowInteractor. Native, because a QOpenGLWidget's
/// frame is composed by Qt into the whole top-level window before the swap: on software GL that alone
/// costs more than a decimated orbit frame (docs/performance.md, "Viewport"). The child window takes
/// no keyboard focus; its mouse events are handled by this widget, so keys, shortcuts, drops and
/// synthetic test events all go through the widget.
/// Left drag orbits, middle drag (or Shift+left) pans, right drag / wheel zooms; a click without a drag
/// picks (nearest candidate, or any vertex with Ctrl; Shift: a bone; Ctrl+Shift: the point inside). Keys: arrows orbit, Shift+arrows pan, +/- zoom,
/// R reset, F/S/T front/side/top, W wireframe.
class VtkViewport : public QWidget {
    Q_OBJECT
public:
    enum class ViewDirection { Front, Side, Top };
    /// Joints: each vertex in its dominant joint's colour; Influences: the joints' colours blended by the
    /// weights; Trust: the transfer's matched / inpainted / unreached vertices (setVertexColors).
    enum class ColorMode { Shaded, Textured, Clusters, Heat, Joints, Influences, Trust };
    static constexpr int kColorModeCount = 7;

    explicit VtkViewport(QWidget* parent = nullptr);
    ~VtkViewport() override;

    /// Replaces the mesh; precomputes the decimated interaction stand-in; resets the camera.
    void setSurface(const ViewportSurface& surface);
    /// New positions for the same topology (animation playback); #n×3.
    void setPositions(const Eigen::MatrixX3d& V);
    /// The displayed positions as VTK holds them (#n×3 floats, row-major) for a pose to be written in place
    /// (playback skins straight into it); call positionsWritten() after. Null without a surface.
    float* positionBuffer();
    /// A pose was written into positionBuffer(): normals, the stand-ins, markers and candidates follow.
    void positionsWritten();
    /// Playback (or scrubbing): markers, labels and candidates are hidden, a big mesh shows its stand-in,
    /// posed like the surface, at the interaction resolution; off: full detail, everything shown again.
    void setPlaybackMode(bool on);
    bool isPlaybackMode() const { return m_playback; }
    /// Paint mode (weight brush): a left drag paints instead of orbiting (paintStroke); other buttons navigate.
    void setPaintMode(bool on) { m_paintMode = on; }
    bool isPaintMode() const { return m_paintMode; }
    bool hasSurface() const;
    void clear();

    /// Candidate spheres at welded vertices (radius relative to the mesh size).
    void setCandidates(const std::vector<int>& weldedVertices);
    const std::vector<int>& candidates() const { return m_candidates; }
    void setCandidatesVisible(bool on);
    /// Per-welded-vertex cluster index (for cluster colouring); empty clears.
    void setClusters(const std::vector<int>& clusterOfWelded);
    void setMarkers(const std::vector<ViewportMarker>& markers);
    /// Joint positions (#J×3) and parent indices (-1 = root); empty hides the overlay.
    void setSkeleton(const Eigen::MatrixX3d& joints, const std::vector<int>& parents);
    void setSkeletonVisible(bool on);
    /// A joint of the overlay drawn as a larger cyan sphere (the one being placed); -1: none.
    void setHighlightedJoint(int joint);
    int highlightedJoint() const { return m_highlightedJoint; }
    bool isHighlightShown() const;
    /// The joint whose bone (joint → child segment of the overlay) is drawn nearest to Qt pixel `p`,
    /// within `maxPixels`; -1 if none or the overlay is hidden. Shift+click emits bonePicked with it.
    int pickBone(const QPoint& p, double maxPixels = 8);
    /// The point inside the displayed surface under Qt pixel `p`: the middle between where the view ray
    /// enters it and where it leaves again (inside the limb under the cursor); nullopt if the ray misses.
    /// Ctrl+Shift+click emits insidePicked with it.
    std::optional<Eigen::Vector3d> pickInside(const QPoint& p);
    const Eigen::MatrixX3d& skeletonJoints() const { return m_skeletonJoints; }
    const std::vector<int>& skeletonParents() const { return m_skeletonParents; }
    /// Per-welded-vertex values in [lo, hi] shown as a heat map (ColorMode::Heat).
    void setHeatField(const std::vector<double>& weldedValues, double lo, double hi, const QString& title);
    void setColorMode(ColorMode mode);
    /// The heat field's title ("residual", a joint name); empty without a field.
    QString heatTitle() const { return m_heat.empty() ? QString() : m_heatTitle; }
    ColorMode colorMode() const { return m_colorMode; }
    /// Per-welded-vertex colours for `mode` (Joints, Influences or Trust); empty clears.
    void setVertexColors(ColorMode mode, const std::vector<QColor>& weldedColors);
    /// Whether `mode` has something to show (a texture, clusters, a heat field, vertex colours).
    bool canShow(ColorMode mode) const;
    /// What the surface shows now: the mode asked for, or Shaded when it has nothing to show (no texture,
    /// clusters or heat field); colorModeShown() signals its changes.
    ColorMode shownColorMode() const { return m_shownMode; }
    bool hasTexture() const;
    void setWireframe(bool on);
    bool isWireframe() const { return m_wireframe; }
    void setBackground(const QColor& c);
    QColor background() const { return m_background; }

    void resetView();
    void setViewDirection(ViewDirection d);
    /// Shares one camera between this view and `other` (nullptr unlinks).
    void linkCamera(VtkViewport* other);
    void orbit(double azimuthDeg, double elevationDeg);
    void zoom(double factor);
    /// Moves the camera (same direction and distance) so that world point `x` is at the centre.
    void centerOn(const Eigen::Vector3d& x);
    /// Frame selected: the camera looks at `center` (same direction) from where a ball of `radius` fills the view.
    void frame(const Eigen::Vector3d& center, double radius);
    /// The whole surface in view, seen from the same direction.
    void frameAll();
    /// Diagonal of the displayed surface's bounding box (0 without one).
    double meshSize() const { return hasSurface() ? meshScale() : 0.0; }
    /// Distance of the camera from its focal point.
    double cameraDistance() const;
    /// World point at the centre of the view (the camera's focal point).
    Eigen::Vector3d focalPoint() const;

    /// Welded vertex under Qt pixel `p`: nearest candidate sphere (within a few pixels) or, with
    /// `anyVertex`, the nearest vertex of the picked triangle. -1 if nothing.
    int pickAt(const QPoint& p, bool anyVertex);
    /// Qt pixel where world point `x` is drawn (for tests and tours); (-1,-1) before the first render.
    QPoint pixelOf(const Eigen::Vector3d& x);
    /// Position of welded vertex `v` as currently displayed (posed during playback).
    Eigen::Vector3d weldedPosition(int v) const;
    /// World-space box of the displayed surface projected to a Qt-pixel rectangle.
    QRect projectedBounds();

    /// Renders and shows a frame now (synchronously); returns its time in ms.
    double renderNow();
    /// The picture as rendered into the window's back buffer (renders a frame first, without showing it).
    QImage grabFramebuffer();
    /// The native window's GL context (null before it was first shown) and making it current.
    QOpenGLContext* context() const;
    void makeCurrent();
    void doneCurrent();
    /// The native window the view renders into (it forwards its mouse input to this widget).
    QWindow* nativeWindow() const;
    /// Most stand-in levels a big mesh gets (finest 12k triangles, then about 2.5× fewer each).
    static constexpr int kMaxLodLevels = 4;
    /// Use the decimated stand-in (true) or full detail (false); normally driven by interaction.
    void setInteractiveLod(bool on);
    bool isLodActive() const { return m_lodActive; }
    /// Allows the stand-in at all (on by default; the benchmark turns it off for comparison).
    /// Waits (processing events) until the stand-in of a big mesh is ready; false if none.
    bool waitForLod(int timeoutMs = 60000);
    void setLodEnabled(bool on) { m_lodEnabled = on; if (!on) setInteractiveLod(false); }
    int displayedTriangleCount() const;
    /// Time of the last VTK render (ms), measured around vtkRenderWindowInteractor::Render or the style's render.
    double lastVtkRenderMs() const { return m_lastVtkMs; }
    /// Time of the last paintGL (VTK render if pending + blit into Qt's framebuffer), ms.
    double lastPaintMs() const { return m_lastPaintMs; }
    /// Triangles of stand-in `level` (0 = finest), 0 if there is no such level (yet).
    int lodTriangleCount(int level = 0) const;
    int lodLevelCount() const;
    /// The stand-in level interaction uses now; it adapts to the measured frame time (budget below)
    /// and is kept from one interaction to the next.
    int lodStep() const { return m_lodStep; }
    void setLodStep(int level);
    /// Frame budget while the camera moves, ms (render start to the window's swap; default 25).
    void setInteractionBudgetMs(double ms) { m_interactionBudgetMs = ms; }
    double interactionBudgetMs() const { return m_interactionBudgetMs; }
    /// Last measured interaction frame (render start to swap), ms; 0 before the first.
    double lastInteractionFrameMs() const { return m_lastInteractionMs; }

signals:
    /// A click picked welded vertex `vertex`; `modifiers` as held (Ctrl: any vertex was allowed).
    void vertexPicked(int vertex, Qt::KeyboardModifiers modifiers);
    /// Shift+click on a bone of the skeleton overlay picked `joint` (the bone's parent end).
    void bonePicked(int joint);
    /// Ctrl+Shift+click on the surface: `point` is inside it, under the cursor (see pickInside).
    void insidePicked(const Eigen::Vector3d& point);
    /// Paint mode: a stroke's start (phase 0), each move (1) and end (2, vertex -1) at welded vertex `vertex`
    /// under the cursor (-1 off the surface).
    void paintStroke(int phase, int vertex);
    /// Files were dropped on the view.
    void filesDropped(const QStringList& paths);
    void cameraChanged();
    /// The colouring on screen changed (see shownColorMode).
    void colorModeShown(ColorMode mode);
    /// What canShow() answers may have changed (a new surface, clusters, heat field or vertex colours).
    void colorModesChanged();
    /// A frame of this view reached the screen (the native window swapped its buffers).
    void frameSwapped();

protected:
    void mousePressEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;
    void enterEvent(QEnterEvent* e) override;
    void leaveEvent(QEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    struct Scene;
    class GlWindow;
    friend class GlWindow;
    void initializeGL();
    /// The render window and its callbacks (current context, frames, frame timing): vtk_viewport.cpp.
    void installGlCallbacks();
    /// The surface's, the overlays' and the heat bar's actors.
    void buildActors();
    /// The surface's texture (none when the file cannot be read): vtk_surface.cpp.
    void loadTexture(const QString& path);
    /// Starts computing the decimated stand-ins of a large surface on a worker thread.
    void computeStandIns();
    void paintGL();
    void resizeGL(int w, int h);
    void requestFrame();
    void markNeedsRender();
    void forwardMouse(QMouseEvent* e, unsigned long vtkEvent);
    void rebuildColors();
    void updateNormals();
    void deformStandIns();
    void rebuildMarkers();
    void rebuildCandidateGlyphs();
    void scheduleFullDetail();
    void applyRenderSize();
    void showLodStep();
    void adaptInteraction(double frameMs);
    double meshScale() const;

    std::unique_ptr<Scene> m_scene;
    GlWindow* m_window = nullptr;  // owned by its container, a child of this widget
    QSurface* m_surface = nullptr;
    bool m_inPaint = false;
    bool m_needsRender = true;
    bool m_lodActive = false;
    bool m_interactive = false;  // camera moving: reduced resolution (+ stand-in when ready)
    quint64 m_lodGeneration = 0;
    bool m_lodEnabled = true;
    int m_lodStep = 0;                 // stand-in level used while interacting
    double m_interactionBudgetMs = 25;
    double m_lastInteractionMs = 0;
    QElapsedTimer m_frameClock;        // valid from an interaction frame's first render to its swap
    std::vector<double> m_stepFrames;  // frame times measured at the current step
    int m_skipFrames = 0;
    double m_lastVtkMs = 0;
    int m_stillMultiSamples = 8;       // anti-aliasing of still frames (none while interacting)
    double m_renderScale = 1.0;  // VTK renders at this fraction of the widget's pixels (0.4 while the camera moves)
    double m_lastPaintMs = 0;
    quint64 m_paintCount = 0;
    bool m_wireframe = false;
    bool m_playback = false;
    bool m_paintMode = false;
    bool m_painting = false;
    bool m_normalsStale = false;   // the full surface's normals wait (a stand-in plays)
    bool m_overlayStale = false;   // markers and candidates wait (hidden while playing)
    bool m_candidatesVisible = true;
    int m_weldedCount = 0;
    ColorMode m_colorMode = ColorMode::Shaded;
    ColorMode m_shownMode = ColorMode::Shaded;
    QColor m_background{46, 52, 64};
    QTimer m_fullDetailTimer;
    QPoint m_pressPos;
    bool m_pressed = false;
    bool m_dragged = false;
    std::vector<int> m_candidates;
    std::vector<int> m_clusters;
    std::vector<ViewportMarker> m_markers;
    std::vector<double> m_heat;
    std::vector<QColor> m_vertexColors[3];  // Joints, Influences, Trust
    double m_heatLo = 0, m_heatHi = 1;
    QString m_heatTitle;
    VtkViewport* m_linked = nullptr;
    QMetaObject::Connection m_ctxConnection;
    Eigen::MatrixX3d m_skeletonJoints;   // overlay as last set (for bone picking)
    std::vector<int> m_skeletonParents;
    int m_highlightedJoint = -1;
    void updateHighlight();
};

}  // namespace rt::ui
