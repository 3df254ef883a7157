// rigtransfer: the desktop application.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>

#include "ui/main_window.h"

int main(int argc, char** argv) {
    // What VTK's own Qt widget asks for (see docs/architecture.md): GL 3.2 core, no multisampling.
    QSurfaceFormat fmt;
    fmt.setRenderableType(QSurfaceFormat::OpenGL);
    fmt.setVersion(3, 2);
    fmt.setProfile(QSurfaceFormat::CoreProfile);
    fmt.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
    fmt.setRedBufferSize(8);
    fmt.setGreenBufferSize(8);
    fmt.setBlueBufferSize(8);
    fmt.setAlphaBufferSize(8);
    fmt.setDepthBufferSize(8);
    fmt.setStencilBufferSize(0);
    fmt.setSamples(0);
    QSurfaceFormat::setDefaultFormat(fmt);

    QApplication app(argc, argv);
    QApplication::setApplicationName("RigTransfer");
    QApplication::setOrganizationName("RigTransfer");
    QApplication::setApplicationVersion(RT_VERSION);
    QCommandLineParser parser;
    parser.setApplicationDescription("Transfer a character's skeleton, skin and animations to a static mesh.");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument("files", "PROJECT.rtproj, or SOURCE TARGET", "[files...]");
    parser.process(app);

    rt::ui::MainWindow window;
    window.show();
    return app.exec();
}
