#pragma once
// Private to ui/viewports: VtkViewport's VTK scene (the render window, the surface and its stand-ins, the
// overlays) and the constants its files share. Include only from ui/viewports/*.cpp.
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

#include <QColor>
#include <array>
#include <cmath>

namespace rt::ui {

// Above this many triangles the view keeps decimated stand-ins for camera interaction: a ladder of
// ever coarser meshes, each decimated from the previous one. llvmpipe's cost is per triangle (vertex
// processing and binning run on the calling thread), so the triangle count is what the ladder trades.
inline constexpr int kLodThreshold = 20000;
inline constexpr std::array<int, VtkViewport::kMaxLodLevels> kLodTriangles = {12000, 5000, 2000, 800};
// Fraction of the resolution while the camera moves (0.4: 16 % of the pixels; measured in docs/performance.md).
inline constexpr double kInteractionRenderScale = 0.4;
// Interaction frame budget (render start to swap), below the 33 ms a fluid orbit needs: frames over
// it step down the ladder, frames far under it step back up (docs/performance.md, "Viewport").
inline constexpr double kDefaultInteractionBudgetMs = 25.0;

inline QColor clusterColor(int c) {
    // Golden-angle hues: neighbouring cluster indices get clearly different colours.
    const double h = std::fmod(c * 0.618033988749895, 1.0);
    return QColor::fromHsvF(h, 0.55, 0.95);
}

inline vtkSmartPointer<vtkPoints> toPoints(const Eigen::MatrixX3d& V) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetDataTypeToFloat();
    pts->SetNumberOfPoints(V.rows());
    for (Eigen::Index i = 0; i < V.rows(); ++i) pts->SetPoint(i, V(i, 0), V(i, 1), V(i, 2));
    return pts;
}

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

}  // namespace rt::ui
