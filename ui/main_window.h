#pragma once
#include <QMainWindow>

namespace rt::ui {

/// The application window (grows into the wizard, docks and viewports of the desktop app).
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
};

}  // namespace rt::ui
