// rigtransfer-bench-viewport: frame times of the VTK viewport while the camera moves, with and without
// the decimated interaction stand-in. Run under Xvfb:
//   xvfb-run -a -s "-screen 0 1700x700x24" build/rigtransfer-bench-viewport
// Prints a Markdown table (docs/performance.md, section "Viewport").
#include <QApplication>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QMouseEvent>
#include <QThread>
#include <QWheelEvent>
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "core/io/character_io.h"
#include "ui/viewports/gl_format.h"
#include "ui/viewports/vtk_viewport.h"

using rt::ui::VtkViewport;

namespace {

std::vector<double> g_vtkMs;  // VTK's share of each measured frame
std::vector<double> g_paintMs;  // paintGL's share (VTK render if pending + blit)
int g_shownTriangles = 0;       // triangles the dragged view showed at the end of the last drag

struct Stats {
    double mean = 0, median = 0, p95 = 0, max = 0;
};

Stats stats(std::vector<double> v) {
    Stats s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    s.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    s.median = v[v.size() / 2];
    s.p95 = v[std::min(v.size() - 1, static_cast<size_t>(0.95 * v.size()))];
    s.max = v.back();
    return s;
}

/// One orbit drag of `frames` shown frames on `a`, as a user drags: the event loop runs freely and each
/// time Qt has put a frame of `a` on screen (frameSwapped) the mouse moves on. A frame's time is the
/// interval between two swaps: mouse move → camera → VTK render (paintGL) → blit → Qt's compose and
/// swap of the window, plus Qt's own update scheduling. A view linked to `a` redraws in the same frames.
/// Returns per-frame ms.
std::vector<double> dragFrames(VtkViewport* a, int frames) {
    std::vector<double> swaps;
    g_vtkMs.clear();
    g_paintMs.clear();
    const QPointF c(a->width() / 2.0, a->height() / 2.0);
    QMouseEvent press(QEvent::MouseButtonPress, c, a->mapToGlobal(c), Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(a, &press);
    QElapsedTimer clock;
    int moved = 0;
    auto moveOn = [&] {
        ++moved;
        const QPointF p = c + QPointF(6.0 * moved, 2.0 * std::sin(moved * 0.3));
        QCoreApplication::postEvent(a, new QMouseEvent(QEvent::MouseMove, p, a->mapToGlobal(p), Qt::NoButton, Qt::LeftButton, Qt::NoModifier));
    };
    const auto conn = QObject::connect(a, &VtkViewport::frameSwapped, a, [&] {
        swaps.push_back(clock.nsecsElapsed() / 1e6);
        g_vtkMs.push_back(a->lastVtkRenderMs());
        g_paintMs.push_back(a->lastPaintMs());
        if (static_cast<int>(swaps.size()) <= frames) moveOn();
    });
    clock.start();
    moveOn();
    while (static_cast<int>(swaps.size()) <= frames && clock.elapsed() < 120000) QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents);
    QObject::disconnect(conn);
    g_shownTriangles = a->displayedTriangleCount();
    const QPointF e = c + QPointF(6.0 * moved, 0);
    QMouseEvent release(QEvent::MouseButtonRelease, e, a->mapToGlobal(e), Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(a, &release);
    std::vector<double> ms;
    for (size_t i = 1; i < swaps.size(); ++i) ms.push_back(swaps[i] - swaps[i - 1]);
    if (qEnvironmentVariableIsSet("RT_TRACE"))
        for (double m : ms) std::fprintf(stderr, "frame %.1f\n", m);
    return ms;
}

std::vector<double> stillFrames(VtkViewport* a, int n) {
    std::vector<double> ms;
    g_vtkMs.clear();
    g_paintMs.clear();
    for (int i = 0; i < n; ++i) {
        ms.push_back(a->renderNow());
        g_vtkMs.push_back(a->lastVtkRenderMs());
        g_paintMs.push_back(a->lastPaintMs());
    }
    g_shownTriangles = a->displayedTriangleCount();
    return ms;
}

void settle(int ms) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < ms) {
        QApplication::processEvents();
        QThread::msleep(5);
    }
}

rt::ui::ViewportSurface subdivided(const std::string& path, int times, std::string& label) {
    const rt::Character c = rt::loadCharacter(path);
    rt::TriMesh m = rt::weldSurface(c).mesh;
    const int f0 = m.faceCount();
    for (int i = 0; i < times; ++i) m = rt::subdivideMidpoint(m);
    label = path.substr(path.find_last_of('/') + 1) + " (" + std::to_string(f0) + " tris) subdivided " + std::to_string(times) + "×";
    rt::ui::ViewportSurface s;
    s.V = m.V;
    s.F = m.F;
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    rt::ui::setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    const std::string samples = argc > 1 ? argv[1] : RT_SAMPLES_DIR;
    const int moves = 40;
    const bool quick = qEnvironmentVariableIsSet("RT_BENCH_QUICK");

    QWidget host;
    auto* lay = new QHBoxLayout(&host);
    auto* a = new VtkViewport;
    auto* b = new VtkViewport;
    a->setFixedSize(800, 600);
    b->setFixedSize(800, 600);
    lay->addWidget(a);
    lay->addWidget(b);
    host.show();
    settle(300);

    const struct {
        const char* file;
        int times;
    } meshes[] = {{"f_dress.obj", 0}, {"f_dress.obj", 4}, {"horse_celtic.obj", 4}};

    std::printf("| mesh (each view, 800×600) | triangles | stand-ins | setup ms | mode | shown at end | mean ms | median | p95 | max | VTK render median | paintGL median |\n");
    std::printf("| --- | ---: | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (const auto& m : meshes) {
        std::string label;
        const auto surf = subdivided(samples + "/" + m.file, m.times, label);
        QElapsedTimer t;
        t.start();
        a->setSurface(surf);
        b->setSurface(surf);
        a->waitForLod();
        b->waitForLod();
        const double setupMs = t.nsecsElapsed() / 1e6 / 2;  // per view, including the stand-in (worker thread)
        settle(200);
        stillFrames(a, 2);  // warm up (shader compile, buffer upload)
        stillFrames(b, 2);
        auto row = [&](const char* mode, const std::vector<double>& ms) {
            const Stats s = stats(ms);
            const Stats v = stats(g_vtkMs);
            const Stats pg = stats(g_paintMs);
            std::string levels;
            for (int i = 0; i < a->lodLevelCount(); ++i) levels += (i ? "/" : "") + std::to_string(a->lodTriangleCount(i));
            if (levels.empty()) levels = "none";
            std::printf("| %s | %d | %s | %.0f | %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", label.c_str(), static_cast<int>(surf.F.rows()),
                        levels.c_str(), setupMs, mode, g_shownTriangles, s.mean, s.median, s.p95, s.max, v.median, pg.median);
            std::fflush(stdout);
        };
        row("still frame, full detail", stillFrames(a, quick ? 2 : 8));
        a->setLodEnabled(false);
        if (!quick || surf.F.rows() < 10000) row("orbit, full detail (no stand-in)", dragFrames(a, quick ? 5 : 15));
        a->setLodEnabled(true);
        a->setLodStep(0);
        row("orbit, stand-in, first drag (ladder starts at the finest level)", dragFrames(a, moves));
        row("orbit, stand-in, next drag (level kept)", dragFrames(a, moves));
        a->linkCamera(b);
        a->setLodStep(0);
        b->setLodStep(0);
        dragFrames(a, moves);  // both views find their level
        row("orbit, stand-in, linked cameras (both views), next drag", dragFrames(a, moves));
        a->linkCamera(nullptr);
        settle(400);  // full detail comes back after the drag
        row("first frame after release (full detail)", stillFrames(a, 1));
    }
    return 0;
}
