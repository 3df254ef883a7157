#pragma once
// Step 7: export settings, the path and the Export button.
#include "ui/steps/step_page.h"

class QComboBox;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace rt::ui {

/// `path` with the format's extension added when it has none ("dress_rigged" + glb → "dress_rigged.glb").
QString withExportSuffix(const QString& path, const QString& format);
/// Where an export goes by default: next to the target, "<target name>_rigged.<format>".
QString proposedExportPath(const QString& targetPath, const QString& format);
/// A save dialog that proposes `proposal` and adds `suffix` to a name without one; "" if cancelled.
QString askSaveFileName(QWidget* parent, const QString& title, const QString& proposal, const QString& filter,
                        const QString& suffix);

/// The export step's widgets. Ctrl+E exports also while the cursor is in the path field (a line edit
/// would otherwise take it as "end of line").
class ExportPage : public StepPage {
    Q_OBJECT
public:
    ExportPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent = nullptr);
    void refresh() override;
    void showParameters() override;
    /// The path field as typed ("" : Export asks where).
    QString path() const;
    /// Shows `path` and keeps it in the project's export settings (one undoable step).
    void setPath(const QString& path);

signals:
    void browseRequested();
    void exportRequested();
    void transferRequested();

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    /// The fields into the project's export settings.
    void push();
    QComboBox* m_format = nullptr;
    QSpinBox* m_maxInfluences = nullptr;
    QLineEdit* m_path = nullptr;
    QPushButton* m_export = nullptr;
    QPushButton* m_transfer = nullptr;  ///< "Run the transfer", shown while there is no rig to export
};

}  // namespace rt::ui
