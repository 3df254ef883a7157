// rigtransfer-bench-viewport: frame times of the VTK viewport while the camera moves, with and without
// the decimated interaction stand-in. Run under Xvfb:
//   xvfb-run -a -s "-screen 0 1700x700x24" build/rigtransfer-bench-viewport
// Prints a Markdown table (docs/performance.md, section "Viewport").
// With --playback: clip playback and scrubbing of a rigged 100k-vertex character in both views
// (docs/performance.md, section "Playback").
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

#include <QTimer>
#include <map>
#include <sys/resource.h>

#include "core/io/character_io.h"
#include "core/mesh/skinning.h"
#include "ui/skinned_positions.h"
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

/// `path`'s character on its welded surface, subdivided `times` × (1:4 midpoint; a new vertex takes the mean
/// of its edge's two weight lists), with the skeleton and clips: a rigged character of any size.
rt::Character subdividedCharacter(const std::string& path, int times) {
    const rt::Character c = rt::loadCharacter(path);
    const rt::WeldedSurface w = rt::weldSurface(c);
    std::vector<std::vector<rt::Influence>> W = rt::weldedWeights(c, w);
    Eigen::MatrixX3d V = w.mesh.V;
    Eigen::MatrixX3i F = w.mesh.F;
    for (int level = 0; level < times; ++level) {
        std::map<std::pair<int, int>, int> mid;
        std::vector<Eigen::RowVector3d> extra;
        auto midpoint = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const int id = static_cast<int>(V.rows() + extra.size());
            extra.push_back(0.5 * (V.row(a) + V.row(b)));
            std::map<int, double> merged;
            for (const auto& i : W[a]) merged[i.joint] += 0.5 * i.weight;
            for (const auto& i : W[b]) merged[i.joint] += 0.5 * i.weight;
            std::vector<rt::Influence> list;
            for (const auto& [j, x] : merged) list.push_back({j, x});
            std::sort(list.begin(), list.end(), [](const auto& p, const auto& q) { return p.weight > q.weight; });
            W.push_back(list);
            return mid[key] = id;
        };
        Eigen::MatrixX3i F2(4 * F.rows(), 3);
        for (Eigen::Index f = 0; f < F.rows(); ++f) {
            const int a = F(f, 0), b = F(f, 1), c2 = F(f, 2);
            const int ab = midpoint(a, b), bc = midpoint(b, c2), ca = midpoint(c2, a);
            F2.row(4 * f) << a, ab, ca;
            F2.row(4 * f + 1) << ab, b, bc;
            F2.row(4 * f + 2) << ca, bc, c2;
            F2.row(4 * f + 3) << ab, bc, ca;
        }
        Eigen::MatrixX3d V2(V.rows() + static_cast<Eigen::Index>(extra.size()), 3);
        V2.topRows(V.rows()) = V;
        for (size_t i = 0; i < extra.size(); ++i) V2.row(V.rows() + static_cast<Eigen::Index>(i)) = extra[i];
        V = V2;
        F = F2;
    }
    rt::Character out;
    rt::Mesh m;
    m.name = "subdivided";
    m.V = V;
    m.F = F;
    m.skin.weights = W;
    out.meshes.push_back(m);
    out.skeleton = c.skeleton;
    out.animations = c.animations;
    return out;
}

double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Clip playback and scrubbing in both views: the app's way (skinned into the views' arrays, stand-ins
/// posed while playing) and the way before (poseCharacter + setPositions, full detail every frame).
int benchPlayback(VtkViewport* a, VtkViewport* b, const std::string& samples) {
    const bool quick = qEnvironmentVariableIsSet("RT_BENCH_QUICK");
    const rt::Character ch = subdividedCharacter(samples + "/m_naked.gltf", 4);
    const int clip = ch.findAnimation("walk");
    const double duration = ch.animations[clip].duration;
    rt::ui::ViewportSurface surface;
    surface.V = ch.meshes[0].V;
    surface.F = ch.meshes[0].F;
    for (VtkViewport* v : {a, b}) v->setSurface(surface);
    a->waitForLod();
    b->waitForLod();
    settle(200);
    rt::ui::SkinnedPositions skin;
    skin.build(ch);
    std::printf("| m_naked subdivided 4× (each view, 800×600): %d vertices, %d triangles, clip \"walk\" | frames/s shown | frame ms median | p95 | triangles drawn (view 1, end) | CPU per tick ms (both views) | process CPU | scrub step ms median | p95 | max |\n",
                static_cast<int>(surface.V.rows()), static_cast<int>(surface.F.rows()));
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (const bool before : {false, true}) {
        // One tick: the pose of time t into both views, as the app's timer does it.
        std::vector<double> tickMs;
        auto tick = [&](double t) {
            QElapsedTimer c;
            c.start();
            for (VtkViewport* v : {a, b}) {
                if (before) {
                    v->setPositions(rt::poseCharacter(ch, clip, t)[0]);
                } else {
                    skin.pose(ch, clip, t, v->positionBuffer());
                    v->positionsWritten();
                }
            }
            tickMs.push_back(c.nsecsElapsed() / 1e6);
        };
        for (VtkViewport* v : {a, b}) v->setPlaybackMode(!before);
        settle(100);
        // Playback: a 15 ms timer (as the app's), real-time clip; frames counted as they reach the screen.
        std::vector<double> swaps;
        QElapsedTimer clock;
        const auto conn = QObject::connect(a, &VtkViewport::frameSwapped, a, [&] { swaps.push_back(clock.nsecsElapsed() / 1e6); });
        QTimer timer;
        timer.setInterval(15);
        QObject::connect(&timer, &QTimer::timeout, [&] { tick(std::fmod(clock.nsecsElapsed() / 1e9, duration)); });
        const double seconds = quick ? 1.5 : 5.0;
        const double cpu0 = cpuSeconds();
        clock.start();
        timer.start();
        while (clock.elapsed() < seconds * 1000) QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents, 50);
        timer.stop();
        const double cpu = (cpuSeconds() - cpu0) / (clock.nsecsElapsed() / 1e9);
        const int drawn = a->displayedTriangleCount();
        QObject::disconnect(conn);
        std::vector<double> frames;
        for (size_t i = 1; i < swaps.size(); ++i) frames.push_back(swaps[i] - swaps[i - 1]);
        const Stats f = stats(frames);
        const Stats t = stats(tickMs);
        // Scrubbing: each step poses both views and shows them (synchronously), as a slider drag does.
        std::vector<double> steps;
        for (int i = 0; i < (quick ? 10 : 40); ++i) {
            QElapsedTimer c;
            c.start();
            tick(std::fmod(i * 0.037, duration));
            a->renderNow();
            b->renderNow();
            steps.push_back(c.nsecsElapsed() / 1e6);
        }
        const Stats sc = stats(steps);
        std::printf("| %s | %.1f | %.1f | %.1f | %d | %.1f | %.0f %% | %.1f | %.1f | %.1f |\n",
                    before ? "before: poseCharacter + setPositions, full detail" : "app: skinned into the VTK arrays, posed stand-in while playing",
                    frames.empty() ? 0.0 : 1000.0 * frames.size() / (swaps.back() - swaps.front()), f.median, f.p95, drawn, t.median,
                    100 * cpu, sc.median, sc.p95, sc.max);
        std::fflush(stdout);
    }
    for (VtkViewport* v : {a, b}) v->setPlaybackMode(false);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    rt::ui::setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    const bool playback = argc > 1 && std::string(argv[1]) == "--playback";
    if (playback) --argc, ++argv;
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
    if (playback) return benchPlayback(a, b, samples);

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
