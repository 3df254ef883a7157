#include "ui/main_window.h"

#include <QLabel>

namespace rt::ui {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setWindowTitle("RigTransfer");
    setCentralWidget(new QLabel(tr("RigTransfer"), this));
    resize(1280, 800);
}

}  // namespace rt::ui
