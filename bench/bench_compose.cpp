// rigtransfer-bench-compose: the cost of getting a frame on screen with nothing in it, for the two ways
// of hosting GL in a Qt Widgets window: a QOpenGLWidget (Qt composes the whole top-level window before
// each swap) and a native QOpenGLWindow in a window container (swaps only itself). Two 800×600 views
// side by side, as in the app; frames are timed swap to swap with the event loop running. Run under Xvfb:
//   xvfb-run -a -s "-screen 0 1700x700x24" build/rigtransfer-bench-compose
// Prints a Markdown table (docs/performance.md, section "Viewport").
#include <QApplication>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QOpenGLWidget>
#include <QOpenGLWindow>
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <vector>

#include "ui/viewports/gl_format.h"

namespace {

void clearFrame(QOpenGLContext* ctx, int n) {
    QOpenGLFunctions* f = ctx->functions();
    f->glClearColor((n % 10) / 10.0f, 0.3f, 0.3f, 1.0f);
    f->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

struct ClearWidget : QOpenGLWidget {
    int n = 0;
    void paintGL() override { clearFrame(context(), n++); }
};

struct ClearWindow : QOpenGLWindow {
    int n = 0;
    ClearWindow() : QOpenGLWindow(QOpenGLWindow::NoPartialUpdate) {}
    void paintGL() override { clearFrame(context(), n++); }
};

/// Frames of `view` (which has a frameSwapped signal), each requested as soon as the last one swapped.
template <class View>
std::vector<double> frames(View* view, int count) {
    std::vector<double> swaps;
    QElapsedTimer clock;
    const auto conn = QObject::connect(view, &View::frameSwapped, view, [&] {
        swaps.push_back(clock.nsecsElapsed() / 1e6);
        if (static_cast<int>(swaps.size()) <= count) view->update();
    });
    clock.start();
    view->update();
    while (static_cast<int>(swaps.size()) <= count && clock.elapsed() < 60000) QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents);
    QObject::disconnect(conn);
    std::vector<double> ms;
    for (size_t i = 1; i < swaps.size(); ++i) ms.push_back(swaps[i] - swaps[i - 1]);
    return ms;
}

void row(const char* what, std::vector<double> ms) {
    std::sort(ms.begin(), ms.end());
    const double mean = std::accumulate(ms.begin(), ms.end(), 0.0) / ms.size();
    std::printf("| %s | %zu | %.1f | %.1f | %.1f |\n", what, ms.size(), mean, ms[ms.size() / 2], ms[std::min(ms.size() - 1, static_cast<size_t>(0.95 * ms.size()))]);
    std::fflush(stdout);
}

void settle(int ms) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < ms) QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
}

}  // namespace

int main(int argc, char** argv) {
    rt::ui::setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    const int count = 100;
    std::printf("| hosting (two 800×600 views, one redrawn per frame, clear only) | frames | mean ms | median | p95 |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: |\n");
    {
        QWidget host;
        auto* lay = new QHBoxLayout(&host);
        auto* a = new ClearWidget;
        auto* b = new ClearWidget;
        a->setFixedSize(800, 600);
        b->setFixedSize(800, 600);
        lay->addWidget(a);
        lay->addWidget(b);
        host.show();
        settle(500);
        frames(a, 10);
        row("QOpenGLWidget (composed into the window)", frames(a, count));
    }
    {
        QWidget host;
        auto* lay = new QHBoxLayout(&host);
        auto* a = new ClearWindow;
        auto* b = new ClearWindow;
        for (QWindow* w : {static_cast<QWindow*>(a), static_cast<QWindow*>(b)}) {
            QWidget* c = QWidget::createWindowContainer(w);
            c->setFixedSize(800, 600);
            lay->addWidget(c);
        }
        host.show();
        settle(500);
        frames(a, 10);
        row("native QOpenGLWindow in a window container", frames(a, count));
    }
    return 0;
}
