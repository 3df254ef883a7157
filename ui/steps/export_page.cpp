#include "ui/steps/export_page.h"

#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/steps/page_widgets.h"
#include "ui/workers/built_stages.h"

namespace rt::ui {

QString withExportSuffix(const QString& path, const QString& format) {
    if (path.isEmpty() || !QFileInfo(path).suffix().isEmpty()) return path;
    return path + "." + format;
}

QString proposedExportPath(const QString& targetPath, const QString& format) {
    const QFileInfo t(targetPath);
    const QString name = (t.completeBaseName().isEmpty() ? QString("target") : t.completeBaseName()) + "_rigged." + format;
    return targetPath.isEmpty() ? name : t.absoluteDir().filePath(name);
}

QString askSaveFileName(QWidget* parent, const QString& title, const QString& proposal, const QString& filter,
                        const QString& suffix) {
    QFileDialog dialog(parent, title, proposal, filter);
    dialog.setAcceptMode(QFileDialog::AcceptSave);
    dialog.setDefaultSuffix(suffix);
    dialog.selectFile(proposal);
    if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty()) return {};
    return dialog.selectedFiles().front();
}

ExportPage::ExportPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(6, title, doc, worker, parent) {
    m_format = new QComboBox;
    m_format->setObjectName("exportFormat");
    m_format->addItems({"glb", "gltf", "dae"});
#ifdef RT_HAVE_FBX_EXPORT
    m_format->addItem("fbx");  // with the FBX writer (core/io/fbx_writer)
#endif
    m_maxInfluences = new QSpinBox;
    m_maxInfluences->setRange(1, 8);
    m_maxInfluences->setValue(4);
    m_path = new QLineEdit;
    m_path->setObjectName("exportPath");
    m_path->setPlaceholderText(tr("empty: Export asks where"));
    m_path->installEventFilter(this);
    auto* browse = new QPushButton(tr("…"));
    browse->setToolTip(tr("Choose the file"));
    m_export = namedButton(tr("Export (Ctrl+E)"), "exportButton");
    m_export->setShortcut(QKeySequence("Ctrl+E"));
    m_transfer = namedButton(tr("Run the transfer (step 5)"), "exportRunTransfer",
                             tr("A project keeps the correspondence, not the rig: the transfer makes it again"));
    connect(m_format, &QComboBox::currentIndexChanged, this, &ExportPage::push);
    connect(m_maxInfluences, &QSpinBox::valueChanged, this, &ExportPage::push);
    connect(m_path, &QLineEdit::editingFinished, this, &ExportPage::push);
    connect(browse, &QPushButton::clicked, this, &ExportPage::browseRequested);
    connect(m_export, &QPushButton::clicked, this, &ExportPage::exportRequested);
    connect(m_transfer, &QPushButton::clicked, this, &ExportPage::transferRequested);
    // Two rows: the page is narrow between the docks.
    auto* grid = new QGridLayout;
    grid->addWidget(new QLabel(tr("format")), 0, 0);
    grid->addWidget(m_format, 0, 1);
    grid->addWidget(new QLabel(tr("max influences")), 0, 2);
    grid->addWidget(m_maxInfluences, 0, 3);
    grid->setColumnStretch(4, 1);
    auto* row = new QHBoxLayout;
    row->addWidget(m_path, 1);
    row->addWidget(browse);
    row->addWidget(m_export);
    row->addWidget(m_transfer);
    grid->addLayout(row, 1, 0, 1, 5);
    addRow(grid);
}

void ExportPage::push() {
    ExportSettings e;
    e.format = m_format->currentText().toStdString();
    e.maxInfluences = m_maxInfluences->value();
    e.path = m_path->text().toStdString();
    commands::setExportSettings(*m_doc, e);
}

QString ExportPage::path() const { return m_path->text(); }

void ExportPage::setPath(const QString& path) {
    m_path->setText(path);
    push();
}

void ExportPage::showParameters() {
    const ExportSettings& e = m_doc->project().exportSettings;
    const QSignalBlocker b1(m_format), b2(m_maxInfluences), b3(m_path);
    m_maxInfluences->setValue(e.maxInfluences);
    m_format->setCurrentText(QString::fromStdString(e.format));
    m_path->setText(QString::fromStdString(e.path));
}

void ExportPage::refresh() {
    const bool rigged = m_doc->hasResult(Stage::Transfer);
    m_export->setEnabled(!busy() && rigged);
    m_transfer->setVisible(!rigged);
    m_transfer->setEnabled(!busy() && transferBuiltIn() && m_doc->hasResult(Stage::Correspondence));
}

bool ExportPage::eventFilter(QObject* watched, QEvent* event) {
    // QLineEdit accepts Ctrl+E's shortcut override (emacs "end of line"): refuse it so the shortcut fires.
    if (watched == m_path && event->type() == QEvent::ShortcutOverride) {
        auto* key = static_cast<QKeyEvent*>(event);
        if (key->key() == Qt::Key_E && key->modifiers() == Qt::ControlModifier) {
            event->ignore();
            return true;
        }
    }
    return StepPage::eventFilter(watched, event);
}

}  // namespace rt::ui
