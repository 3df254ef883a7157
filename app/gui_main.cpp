// rigtransfer: the desktop application.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <cstdio>
#include <cstring>

#include "ui/main_window.h"
#include "ui/viewports/gl_format.h"

int main(int argc, char** argv) {
    // --version and --help answer without a display (QApplication needs one), e.g. on a build server.
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--version") == 0 || std::strcmp(argv[i], "-v") == 0) {
            std::printf("rigtransfer " RT_VERSION "\n");
            return 0;
        }
        if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
            std::printf("usage: rigtransfer [PROJECT.rtproj | SOURCE TARGET]\n\n"
                        "Transfer a character's skeleton, skin and animations to a static mesh.\n"
                        "  PROJECT.rtproj   open a saved project\n"
                        "  SOURCE TARGET    start a project on a rigged SOURCE and a static TARGET\n"
                        "  -h, --help       this help\n  -v, --version    the version\n");
            return 0;
        }
    }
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
