// rigtransfer: the desktop application.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <cstdio>

#include "ui/main_window.h"
#include "ui/viewports/gl_format.h"

int main(int argc, char** argv) {
    rt::ui::setDefaultSurfaceFormat();  // before QApplication (see ui/viewports/gl_format.h)

    QApplication app(argc, argv);
    QApplication::setApplicationName("RigTransfer");
    QApplication::setOrganizationName("RigTransfer");
    QApplication::setApplicationVersion(RT_VERSION);
    QCommandLineParser parser;
    parser.setApplicationDescription("Transfer a character's skeleton, skin and animations to a static mesh.");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument("files", "PROJECT.rtproj, or SOURCE TARGET", "[PROJECT.rtproj | SOURCE TARGET]");
    QCommandLineOption tour("screenshot-tour", "Save screenshots of a transfer on the samples into DIR, then quit.", "DIR");
    tour.setFlags(QCommandLineOption::HiddenFromHelp);
    parser.addOption(tour);
    parser.process(app);
    const QStringList files = parser.positionalArguments();

    rt::ui::MainWindow window;
    window.show();
    if (parser.isSet(tour)) {
        if (files.size() != 2 && files.size() != 3) {
            std::fprintf(stderr, "error: --screenshot-tour needs SOURCE TARGET [MARKERS]\n");
            return 64;
        }
        window.setQuietDialogs(true);
        return window.runScreenshotTour(parser.value(tour), files[0], files[1], files.value(2)) ? 0 : 1;
    }
    if (files.size() == 1) {
        window.openProject(files[0]);
    } else if (files.size() == 2) {
        window.loadInputs(files[0], files[1]);
    } else if (files.size() > 2) {
        std::fprintf(stderr, "usage: rigtransfer [PROJECT.rtproj | SOURCE TARGET]\n");
        return 64;
    } else {
        window.offerRecovery();
    }
    return app.exec();
}
