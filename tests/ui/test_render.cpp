// Rendering: each viewport's framebuffer holds the mesh (not only the background), overlays and heat
// maps change the picture, wireframe thins it, the decimated stand-in still covers the silhouette.
#include <QHBoxLayout>
#include <QScreen>
#include <QTemporaryDir>
#include <QtTest>

#include "core/io/character_io.h"
#include "tests/support/shapes.h"
#include "tests/ui/ui_test_support.h"
#include "ui/viewports/vtk_viewport.h"

using namespace rt;
using namespace rt::ui;

namespace {

ViewportSurface surfaceOf(const Character& c) {
    const WeldedSurface w = weldSurface(c);
    ViewportSurface s;
    Eigen::Index nv = 0, nf = 0;
    for (const auto& m : c.meshes) nv += m.V.rows(), nf += m.F.rows();
    s.V.resize(nv, 3);
    s.F.resize(nf, 3);
    Eigen::Index vo = 0, fo = 0;
    for (const auto& m : c.meshes) {
        s.V.middleRows(vo, m.V.rows()) = m.V;
        s.F.middleRows(fo, m.F.rows()) = m.F.array() + static_cast<int>(vo);
        vo += m.V.rows();
        fo += m.F.rows();
    }
    s.weldedOf = w.weldedOf;
    s.weldedV = w.mesh.V;
    return s;
}

/// A plain mesh as a view surface (no UVs, welded = displayed).
ViewportSurface surfaceOf(const TriMesh& m) {
    ViewportSurface s;
    s.V = m.V;
    s.F = m.F;
    return s;
}

struct Coverage {
    int differing = 0;  ///< pixels in the rect differing from the background
    int area = 0;
    int outside = 0;    ///< differing pixels outside the rect (should be none: labels/overlays off)
    double fraction() const { return area ? double(differing) / area : 0; }
};

/// Pixels differing from `bg` by more than 40 (sum of |ΔR|+|ΔG|+|ΔB|) inside / outside `r`.
Coverage coverage(const QImage& img, const QRect& r, const QColor& bg) {
    Coverage c;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const QColor p = img.pixelColor(x, y);
            const bool diff = std::abs(p.red() - bg.red()) + std::abs(p.green() - bg.green()) + std::abs(p.blue() - bg.blue()) > 40;
            if (r.contains(x, y)) {
                ++c.area;
                c.differing += diff;
            } else {
                c.outside += diff;
            }
        }
    return c;
}

}  // namespace

class TestRender : public QObject {
    Q_OBJECT
    QWidget m_host;
    VtkViewport* m_a = nullptr;
    VtkViewport* m_b = nullptr;

private slots:
    void initTestCase() {
        auto* lay = new QHBoxLayout(&m_host);
        m_a = new VtkViewport;
        m_b = new VtkViewport;
        m_a->setFixedSize(400, 300);
        m_b->setFixedSize(400, 300);
        lay->addWidget(m_a);
        lay->addWidget(m_b);
        m_a->setSurface(surfaceOf(loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf")));
        m_b->setSurface(surfaceOf(loadCharacter(RT_SAMPLES_DIR "/horse_celtic.obj")));
        m_host.show();
        QVERIFY(QTest::qWaitForWindowExposed(&m_host));
        m_a->renderNow();
        m_b->renderNow();
    }

    // Threshold: a standing human covers about 25-35% of its projected bounding box in a front view,
    // a horse about 35-50% in a side view; require 12% (and at most 1% of stray pixels outside).
    void meshPixelsAreThere_data() {
        QTest::addColumn<int>("view");
        QTest::newRow("human, front") << 0;
        QTest::newRow("horse, side") << 1;
    }
    void meshPixelsAreThere() {
        QFETCH(int, view);
        VtkViewport* v = view == 0 ? m_a : m_b;
        if (view == 1) v->setViewDirection(VtkViewport::ViewDirection::Side);
        v->renderNow();
        const QImage img = v->grabFramebuffer();
        QCOMPARE(img.size(), QSize(400, 300));
        const QRect r = v->projectedBounds();
        QVERIFY2(r.width() > 40 && r.height() > 40, "the mesh projects to a sizeable rectangle");
        const Coverage c = coverage(img, r, v->background());
        qInfo("view %d: %d of %d pixels in the projected box differ from the background (%.1f%%), %d outside", view,
              c.differing, c.area, 100 * c.fraction(), c.outside);
        QVERIFY2(c.fraction() > 0.12, "mesh pixels present in the projected area");
        QVERIFY2(c.outside < 0.01 * img.width() * img.height(), "nothing drawn outside the mesh's box");
        // The background really is the background: a corner pixel.
        QCOMPARE(img.pixelColor(2, 2).rgb(), v->background().rgb());
    }

    void meshPixelsReachTheScreen() {
        // What the X server shows (the native child window's swapped frame), read back from the screen.
        m_a->setViewDirection(VtkViewport::ViewDirection::Front);
        m_a->renderNow();
        QTest::qWait(50);
        const QPoint origin = m_a->mapTo(&m_host, QPoint(0, 0));
        const QImage img = m_host.screen()->grabWindow(m_host.winId(), origin.x(), origin.y(), m_a->width(), m_a->height()).toImage();
        QCOMPARE(img.size(), m_a->size());
        const QRect r = m_a->projectedBounds();
        const Coverage c = coverage(img, r, m_a->background());
        qInfo("on screen: %d of %d pixels in the projected box differ from the background (%.1f%%), %d outside", c.differing, c.area,
              100 * c.fraction(), c.outside);
        QVERIFY2(c.fraction() > 0.12, "mesh pixels on the screen in the projected area");
        QVERIFY2(c.outside < 0.01 * img.width() * img.height(), "nothing drawn outside the mesh's box");
        QCOMPARE(img.pixelColor(2, 2).rgb(), m_a->background().rgb());
        // And it is the same picture as the back buffer read: at most 1 % of the pixels differ.
        const QImage back = m_a->grabFramebuffer().convertToFormat(QImage::Format_RGB32);
        const QImage front = img.convertToFormat(QImage::Format_RGB32);
        int differ = 0;
        for (int y = 0; y < front.height(); ++y)
            for (int x = 0; x < front.width(); ++x) differ += (front.pixel(x, y) & 0xffffff) != (back.pixel(x, y) & 0xffffff);
        qInfo("screen vs back buffer: %d pixels differ", differ);
        QVERIFY(differ < 0.01 * front.width() * front.height());
    }

    void nativeWindowInputReachesTheView() {
        // Real mouse input lands on the native child window; it must pick, orbit and give the widget focus.
        m_a->setViewDirection(VtkViewport::ViewDirection::Front);
        m_a->renderNow();
        QWindow* w = m_a->nativeWindow();
        QVERIFY(w && w->isExposed());
        QCOMPARE(w->size(), m_a->size());
        // The vertex nearest to the view centre, as a candidate: a click on its pixel picks it.
        const Eigen::MatrixX3d& V = surfaceOf(loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf")).weldedV;
        const QPoint centre(m_a->width() / 2, m_a->height() / 2);
        int best = -1;
        double bestD = 1e9;
        for (Eigen::Index i = 0; i < V.rows(); ++i) {
            const QPoint p = m_a->pixelOf(V.row(i).transpose());
            const double d = (p - centre).manhattanLength();
            if (d < bestD && m_a->pickAt(p, true) == i) bestD = d, best = static_cast<int>(i);
        }
        QVERIFY(best >= 0);
        m_a->setCandidates({best});
        m_a->renderNow();
        QSignalSpy picked(m_a, &VtkViewport::vertexPicked);
        m_host.activateWindow();
        QTest::mouseClick(w, Qt::LeftButton, Qt::NoModifier, m_a->pixelOf(V.row(best).transpose()));
        QTRY_COMPARE(picked.count(), 1);
        QCOMPARE(picked.at(0).at(0).toInt(), best);
        QVERIFY(m_a->hasFocus() || !m_host.isActiveWindow());
        // A drag on the native window orbits the camera: the vertex moves on screen.
        const QPoint before = m_a->pixelOf(V.row(best).transpose());
        QSignalSpy moved(m_a, &VtkViewport::cameraChanged);
        QTest::mousePress(w, Qt::LeftButton, Qt::NoModifier, centre);
        for (int i = 1; i <= 10; ++i) QTest::mouseMove(w, centre + QPoint(8 * i, 0));
        QTest::mouseRelease(w, Qt::LeftButton, Qt::NoModifier, centre + QPoint(80, 0));
        QVERIFY(moved.count() > 0);
        m_a->setInteractiveLod(false);  // full detail now, not after the quarter-second timer
        m_a->renderNow();
        QVERIFY((m_a->pixelOf(V.row(best).transpose()) - before).manhattanLength() > 5);
        m_a->setCandidates({});
        m_a->setViewDirection(VtkViewport::ViewDirection::Front);
    }

    void wireframeThinsThePicture() {
        m_a->setViewDirection(VtkViewport::ViewDirection::Front);
        m_a->renderNow();
        const QRect r = m_a->projectedBounds();
        const Coverage solid = coverage(m_a->grabFramebuffer(), r, m_a->background());
        m_a->setWireframe(true);
        m_a->renderNow();
        const Coverage wire = coverage(m_a->grabFramebuffer(), r, m_a->background());
        m_a->setWireframe(false);
        QVERIFY(wire.differing > 0);
        QVERIFY2(wire.differing < solid.differing, "wireframe draws fewer pixels than the shaded surface");
    }

    void heatMapColoursTheMesh() {
        m_a->renderNow();
        const QRect r = m_a->projectedBounds();
        auto redPixels = [&] {
            const QImage img = m_a->grabFramebuffer();
            int n = 0;
            for (int y = r.top(); y <= r.bottom(); ++y)
                for (int x = r.left(); x <= r.right(); ++x) {
                    const QColor p = img.pixelColor(x, y);
                    n += p.red() > 150 && p.green() < 90 && p.blue() < 90;
                }
            return n;
        };
        const int before = redPixels();
        std::vector<double> field;
        const int nw = static_cast<int>(surfaceOf(loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf")).weldedV.rows());
        for (int i = 0; i < nw; ++i) field.push_back(m_a->weldedPosition(i).y());  // height: feet blue, head red
        m_a->setHeatField(field, 0, 3.9, "height");
        m_a->setColorMode(VtkViewport::ColorMode::Heat);
        m_a->renderNow();
        const int after = redPixels();
        m_a->setColorMode(VtkViewport::ColorMode::Shaded);
        qInfo("red pixels: shaded %d, heat map %d", before, after);
        QVERIFY(before < 20);
        QVERIFY2(after > 200, "the upper body turns red in a height heat map");
    }

    void skeletonOverlayDrawsOverTheMesh() {
        m_a->renderNow();
        const QImage plain = m_a->grabFramebuffer();
        Eigen::MatrixX3d J(2, 3);
        J << 0.6, 0.5, 0.05, 0.6, 3.0, 0.05;  // a long vertical bone beside the spine (inside the mesh's depth range)
        m_a->setSkeleton(J, {-1, 0});
        m_a->renderNow();
        const QImage withBones = m_a->grabFramebuffer();
        m_a->setSkeleton({}, {});
        int orange = 0;
        for (int y = 0; y < withBones.height(); ++y)
            for (int x = 0; x < withBones.width(); ++x) {
                const QColor p = withBones.pixelColor(x, y), q = plain.pixelColor(x, y);
                orange += p != q && p.red() > 120 && p.red() > p.green() && p.green() > p.blue() + 20;  // orange-ish
            }
        QVERIFY2(orange > 30, "bone pixels drawn");
    }

    void textureIsShownWhenItExists() {
        // A sphere whose UVs map the whole surface into a pure red texture written to a temporary PNG.
        QTemporaryDir tmp;
        const QString png = tmp.filePath("red.png");
        QImage tex(64, 64, QImage::Format_RGB32);
        tex.fill(QColor(255, 0, 0));
        QVERIFY(tex.save(png));
        const TriMesh m = test::icosphere(1.0, 3);
        ViewportSurface s;
        s.V = m.V;
        s.F = m.F;
        s.UV.resize(m.vertexCount(), 2);
        for (int i = 0; i < m.vertexCount(); ++i) s.UV.row(i) << 0.5 + 0.4 * m.V(i, 0), 0.5 + 0.4 * m.V(i, 1);
        s.texturePath = tmp.filePath("missing.png");
        m_b->setSurface(s);
        QVERIFY(!m_b->hasTexture());  // a texture file that does not exist is ignored
        s.texturePath = png;
        m_b->setSurface(s);
        QVERIFY(m_b->hasTexture());
        auto reddish = [&] {
            m_b->renderNow();
            const QImage img = m_b->grabFramebuffer();
            int n = 0;
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x) {
                    const QColor p = img.pixelColor(x, y);
                    n += p.red() > 120 && p.green() < 60 && p.blue() < 60;
                }
            return n;
        };
        m_b->setColorMode(VtkViewport::ColorMode::Shaded);
        const int shaded = reddish();
        m_b->setColorMode(VtkViewport::ColorMode::Textured);
        const int textured = reddish();
        m_b->setColorMode(VtkViewport::ColorMode::Shaded);
        qInfo("red pixels: shaded %d, textured %d", shaded, textured);
        QCOMPARE(shaded, 0);
        QVERIFY2(textured > 5000, "the textured sphere is red");
    }

    void lodStandInCoversTheSilhouette() {
        // Icosphere with 6 subdivisions: 81920 triangles, above the stand-in threshold.
        const TriMesh m = test::icosphere(1.0, 6);
        m_b->setSurface(surfaceOf(m));
        QVERIFY(m_b->waitForLod());
        QVERIFY(m_b->lodTriangleCount() > 0);
        QVERIFY(m_b->lodTriangleCount() < m.faceCount() / 4);
        m_b->renderNow();
        const QRect r = m_b->projectedBounds();
        const Coverage full = coverage(m_b->grabFramebuffer(), r, m_b->background());
        m_b->setInteractiveLod(true);
        QVERIFY(m_b->isLodActive());
        m_b->renderNow();
        const Coverage lod = coverage(m_b->grabFramebuffer(), r, m_b->background());
        m_b->setInteractiveLod(false);
        qInfo("sphere: full %d px, stand-in %d px", full.differing, lod.differing);
        // A sphere covers pi/4 of its silhouette's box, less of the perspective-projected 3D box: require 45%.
        // The stand-in must match the full mesh within 3%.
        qInfo("sphere covers %.1f%% of its projected box", 100 * full.fraction());
        QVERIFY(full.fraction() > 0.45);
        QVERIFY(std::abs(lod.differing - full.differing) < 0.03 * full.differing);
    }

    /// Drags on `v` as a user does: the event loop runs and the mouse moves on after each frame Qt
    /// shows (frameSwapped), `frames` times.
    static void drag(VtkViewport* v, int frames) {
        const QPoint c(v->width() / 2, v->height() / 2);
        QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, c);
        int shown = 0;
        const auto conn = connect(v, &VtkViewport::frameSwapped, v, [&] { ++shown; });
        for (int i = 1; i <= frames; ++i) {
            const int before = shown;
            QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(4 * i, 0)), v->mapToGlobal(QPointF(c + QPoint(4 * i, 0))), Qt::NoButton,
                             Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(v, &move);
            QTRY_VERIFY_WITH_TIMEOUT(shown > before, 5000);
        }
        disconnect(conn);
        QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, c + QPoint(4 * frames, 0));
    }

    void standInLadderFollowsTheFrameBudget() {
        // A 81920-triangle sphere gets a ladder of stand-ins, each coarser than the one before.
        const TriMesh m = test::icosphere(1.0, 6);
        m_b->setSurface(surfaceOf(m));
        QVERIFY(m_b->waitForLod());
        QCOMPARE(m_b->lodLevelCount(), VtkViewport::kMaxLodLevels);
        for (int i = 1; i < m_b->lodLevelCount(); ++i) QVERIFY(m_b->lodTriangleCount(i) < m_b->lodTriangleCount(i - 1) / 2);
        QVERIFY(m_b->lodTriangleCount(m_b->lodLevelCount() - 1) > 200);
        QCOMPARE(m_b->lodStep(), 0);
        // No frame fits a 0.01 ms budget: the drag walks down to the coarsest level (two frames per
        // step, one skipped after each switch) and shows it.
        m_b->setInteractionBudgetMs(0.01);
        drag(m_b, 14);
        QCOMPARE(m_b->lodStep(), m_b->lodLevelCount() - 1);
        QVERIFY(m_b->lastInteractionFrameMs() > 0);
        // The level is kept for the next interaction ...
        m_b->setInteractiveLod(true);
        QCOMPARE(m_b->displayedTriangleCount(), m_b->lodTriangleCount(m_b->lodLevelCount() - 1));
        m_b->setInteractiveLod(false);
        QCOMPARE(m_b->displayedTriangleCount(), m.faceCount());  // still frames are full detail
        // ... and every frame fits a 10 s budget: six frames per step climb back to the finest.
        m_b->setInteractionBudgetMs(10000);
        drag(m_b, 30);
        QCOMPARE(m_b->lodStep(), 0);
        m_b->setInteractionBudgetMs(25);
    }
};

QTEST_MAIN(TestRender)
#include "test_render.moc"
