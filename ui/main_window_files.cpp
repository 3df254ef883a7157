// MainWindow's actions on files and stages: loading inputs, running the stages (through the StageLauncher),
// exporting, marker files, projects (open, save, recent files) and the autosave.
#include <QCloseEvent>
#include <QDateTime>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QLineEdit>
#include <QMenu>
#include <QMessageBox>
#include <QSettings>
#include <QStandardPaths>
#include <QTimer>
#include <QUndoStack>
#include <filesystem>

#include "core/markers/marker_io.h"
#include "core/pipeline/project_stages.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/steps/export_page.h"
#include "ui/weight_edits.h"
#include "ui/workers/stage_launcher.h"
#include "ui/workers/stage_worker.h"

namespace rt::ui {

// ---- stages ------------------------------------------------------------------------------------

bool MainWindow::loadInput(int side, const QString& path) {
    return m_launcher->load(side == 0 ? path : QString(), side == 1 ? path : QString(), [this, side](auto s, auto t) {
        auto lc = side == 0 ? s : t;
        const int had = m_doc->project().markers.size();
        const commands::KeptMarkers kept = commands::setInput(*m_doc, side, lc);
        if (had > 0) logKeptMarkers(kept, side);
        log(tr("loaded %1: %2 vertices, %3 triangles, %4 joints (%5 ms)")
                .arg(QString::fromStdString(lc->path)).arg(lc->character.vertexCount()).arg(lc->character.faceCount())
                .arg(lc->character.skeleton.jointCount()).arg(lc->loadMs, 0, 'f', 0));
        for (const auto& w : lc->character.warnings) log(tr("  import warning: %1").arg(QString::fromStdString(w)));
    });
}

bool MainWindow::loadInputs(const QString& source, const QString& target) {
    return m_launcher->load(source, target, [this](auto s, auto t) {
        m_doc->undoStack()->beginMacro(tr("Load source and target"));
        const int had = m_doc->project().markers.size();
        const commands::KeptMarkers keptS = commands::setInput(*m_doc, 0, s);
        const commands::KeptMarkers keptT = commands::setInput(*m_doc, 1, t);
        m_doc->undoStack()->endMacro();
        if (had > 0) logKeptMarkers({keptT.kept, keptS.dropped + keptT.dropped}, 2);
        for (auto& lc : {s, t}) {
            log(tr("loaded %1: %2 vertices, %3 triangles, %4 joints, %5 clips (%6 ms)")
                    .arg(QString::fromStdString(lc->path)).arg(lc->character.vertexCount()).arg(lc->character.faceCount())
                    .arg(lc->character.skeleton.jointCount()).arg(lc->character.animations.size()).arg(lc->loadMs, 0, 'f', 0));
            for (const auto& w : lc->character.warnings) log(tr("  import warning: %1").arg(QString::fromStdString(w)));
        }
    });
}

bool MainWindow::runCandidates() {
    if (!hasCandidatesStage()) {
        reportFailure(tr("Candidates"), tr("The candidate stage is not part of this build yet."));
        return false;
    }
    return m_launcher->candidates();
}

std::string MainWindow::effectiveCorrespondenceMethod() const { return m_launcher->effectiveCorrespondenceMethod(); }

bool MainWindow::runCorrespondence() { return m_launcher->correspondence(); }

bool MainWindow::runTransfer() {
    if (!hasTransferStage()) {
        reportFailure(tr("Transfer"), tr("The skeleton and skin transfer stage is not part of this build yet."));
        return false;
    }
    return m_launcher->transfer();
}

bool MainWindow::exportResult(const QString& path) {
    if (!m_doc->state().transferred) {
        reportFailure(tr("Export"), tr("Nothing to export: run the transfer first."));
        return false;
    }
    const QString chosen = resolvedExportPath(path);
    if (chosen.isEmpty()) return false;  // the dialog was cancelled
    if (chosen != m_exportPage->path()) m_exportPage->setPath(chosen);
    return m_launcher->exportRig(chosen);
}

QString MainWindow::chooseSaveFile(const QString& title, const QString& proposal, const QString& filter, const QString& suffix) {
    return m_saveChooser ? m_saveChooser(title, proposal, filter) : askSaveFileName(this, title, proposal, filter, suffix);
}

QString MainWindow::resolvedExportPath(const QString& path) {
    const QString format = QString::fromStdString(m_doc->project().exportSettings.format);
    QString p = path;
    if (p.isEmpty()) {
        const QString target = m_doc->target() ? QString::fromStdString(m_doc->target()->path) : QString();
        const QString proposal = m_exportPage->path().isEmpty() ? proposedExportPath(target, format)
                                                                : withExportSuffix(m_exportPage->path(), format);
        p = chooseSaveFile(tr("Export rigged target"), proposal,
                           tr("glTF binary (*.glb);;glTF (*.gltf);;Collada (*.dae);;FBX (*.fbx)"), format);
    }
    return withExportSuffix(p, format);
}

bool MainWindow::importMarkers(const QString& path) {
    if (!m_doc->source() || !m_doc->target()) {
        reportFailure(tr("Import markers"), tr("Load the source and the target first."));
        return false;
    }
    try {
        std::vector<std::string> warnings;
        const MarkerSet m = loadMarkers(path.toStdString(), m_doc->source()->welded.mesh, m_doc->target()->welded.mesh, &warnings);
        for (const auto& w : warnings) log(tr("  %1").arg(QString::fromStdString(w)));
        m_pendingSource = m_pendingTarget = -1;
        commands::setMarkers(*m_doc, m, tr("Import %1 marker pairs from %2").arg(m.size()).arg(QFileInfo(path).fileName()));
        log(tr("imported %1 marker pairs from %2").arg(m.size()).arg(path));
        return true;
    } catch (const std::exception& e) {
        reportFailure(tr("Import markers"), QString::fromUtf8(e.what()));
        return false;
    }
}

bool MainWindow::exportMarkers(const QString& path) {
    try {
        MarkerFileInfo info;
        if (m_doc->source()) info.source = QFileInfo(QString::fromStdString(m_doc->source()->path)).fileName().toStdString();
        if (m_doc->target()) info.target = QFileInfo(QString::fromStdString(m_doc->target()->path)).fileName().toStdString();
        info.comment = "written by RigTransfer";
        saveMarkers(m_doc->project().markers, path.toStdString(), info);
        log(tr("exported %1 marker pairs to %2").arg(m_doc->project().markers.size()).arg(path));
        return true;
    } catch (const std::exception& e) {
        reportFailure(tr("Export markers"), QString::fromUtf8(e.what()));
        return false;
    }
}

// ---- files -------------------------------------------------------------------------------------

bool MainWindow::openProject(const QString& path) {
    Project p;
    try {
        p = loadProject(path.toStdString());
    } catch (const std::exception& e) {
        reportFailure(tr("Open project"), QString::fromUtf8(e.what()));
        return false;
    }
    if (!locateInputs(p, path)) return false;
    const QString abs = QFileInfo(path).absoluteFilePath();
    return m_launcher->load(QString::fromStdString(p.sourcePath), QString::fromStdString(p.targetPath),
                            [this, p, abs](auto s, auto t) { applyOpenedProject(p, abs, s, t); });
}

bool MainWindow::locateInputs(Project& p, const QString& path) {
    // Inputs that moved: ask the user where they are now.
    for (std::string* input : {&p.sourcePath, &p.targetPath}) {
        if (input->empty() || std::filesystem::exists(*input)) continue;
        const QString missing = QString::fromStdString(*input);
        if (m_quiet && !m_locator) {
            reportFailure(tr("Open project"), tr("input file is missing: %1").arg(missing));
            return false;
        }
        const QString found = m_locator ? m_locator(missing, QFileInfo(path).absolutePath())
                                        : QFileDialog::getOpenFileName(
                                              this, tr("Locate %1").arg(QFileInfo(missing).fileName()),
                                              QFileInfo(path).absolutePath(),
                                              QString("%1;;All files (*)").arg(QFileInfo(missing).fileName()));
        if (found.isEmpty()) {
            reportFailure(tr("Open project"), tr("input file is missing: %1").arg(QString::fromStdString(*input)));
            return false;
        }
        *input = found.toStdString();
    }
    return true;
}

void MainWindow::applyOpenedProject(const Project& p, const QString& abs, std::shared_ptr<const LoadedCharacter> s,
                                    std::shared_ptr<const LoadedCharacter> t) {
    DocState st;
    st.project = p;
    st.source = s;
    st.target = t;
    // Cached results must still fit the meshes (a changed file invalidates them).
    const DroppedResults dropped = dropUnfitResults(st.project, s ? s->welded.mesh.vertexCount() : -1,
                                                    t ? t->welded.mesh.vertexCount() : -1);
    if (dropped.candidates) log(tr("cached candidates do not fit the meshes any more: dropped"));
    if (dropped.correspondence) log(tr("cached correspondence does not fit the target any more: dropped"));
    if (s) {  // the weight touch-up kept in the project, applied when the transfer runs again
        st.weightEdits = indexedWeightEdits(st.project.weightEdits, s->character.skeleton);
        if (!st.weightEdits.empty()) log(tr("%1 touched-up vertices' weights kept from the project").arg(st.weightEdits.size()));
    }
    st.stamps = openedProjectStamps();
    m_doc->reset(st, abs);
    if (abs == QFileInfo(autosavePath()).absoluteFilePath()) {
        // A recovered autosave: it belongs to the original project (if any) and is unsaved work.
        m_doc->setFilePath(QSettings().value("autosave/original").toString());
        m_doc->undoStack()->resetClean();
        refreshTitle();
        log(tr("recovered unsaved work from %1").arg(abs));
    } else {
        addRecent(abs);
        log(tr("opened %1").arg(abs));
    }
    goToStep(p.wizardStep);
    // The project keeps the correspondence, not the rig: past step 4 the transfer is made again.
    if (p.wizardStep >= 4 && m_doc->project().hasCorrespondence() && hasTransferStage())
        QTimer::singleShot(0, this, [this] {
            if (m_doc->state().transferred || !m_doc->project().hasCorrespondence()) return;
            log(tr("the project keeps the correspondence, not the rig: transferring again"));
            m_launcher->setRecomputing(true);
            if (!runTransfer()) m_launcher->setRecomputing(false);
        });
}

bool MainWindow::saveProjectAs(const QString& path) {
    try {
        const_cast<Project&>(m_doc->project()).wizardStep = m_step;  // UI position only, not an undoable edit
        m_doc->save(QFileInfo(path).absoluteFilePath());
        addRecent(QFileInfo(path).absoluteFilePath());
        QFile::remove(autosavePath());
        log(tr("saved %1").arg(path));
        return true;
    } catch (const std::exception& e) {
        reportFailure(tr("Save"), QString::fromUtf8(e.what()));
        return false;
    }
}

bool MainWindow::save() { return m_doc->filePath().isEmpty() ? saveAs() : saveProjectAs(m_doc->filePath()); }

bool MainWindow::saveAs() {
    QString p = QFileDialog::getSaveFileName(this, tr("Save project"), m_doc->filePath(), tr("RigTransfer projects (*.rtproj)"));
    if (p.isEmpty()) return false;
    if (!p.endsWith(".rtproj")) p += ".rtproj";
    return saveProjectAs(p);
}

bool MainWindow::maybeSave() {
    if (!m_doc->isDirty() || m_quiet) return true;
    const auto r = QMessageBox::warning(this, tr("Unsaved changes"), tr("The project has unsaved changes. Save them?"),
                                        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (r == QMessageBox::Save) return save();
    return r == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (!maybeSave()) {
        e->ignore();
        return;
    }
    m_worker->cancel();
    m_worker->waitForDone();
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
    QFile::remove(autosavePath());
    e->accept();
}

void MainWindow::addRecent(const QString& path) {
    QSettings s;
    QStringList r = s.value("recentFiles").toStringList();
    r.removeAll(path);
    r.prepend(path);
    while (r.size() > 8) r.removeLast();
    s.setValue("recentFiles", r);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    m_recentMenu->clear();
    const QStringList r = QSettings().value("recentFiles").toStringList();
    for (const QString& p : r)
        m_recentMenu->addAction(QFileInfo(p).fileName(), this, [this, p] { if (maybeSave()) openProject(p); })->setToolTip(p);
    m_recentMenu->setEnabled(!r.isEmpty());
}

QString MainWindow::autosavePath() const {
    const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
    QDir().mkpath(dir);
    return dir + "/autosave.rtproj";
}

void MainWindow::autosave() {
    if (!m_doc->isDirty()) return;
    try {
        m_doc->saveCopy(autosavePath());
        QSettings().setValue("autosave/original", m_doc->filePath());
        log(tr("autosaved to %1").arg(autosavePath()));
    } catch (const std::exception& e) {
        log(tr("autosave failed: %1").arg(QString::fromUtf8(e.what())));
    }
}

void MainWindow::offerRecovery() {
    const QString p = autosavePath();
    if (!QFileInfo::exists(p)) return;
    const auto r = QMessageBox::question(this, tr("Recover unsaved work?"),
                                         tr("RigTransfer did not close normally. Recover the autosaved project from %1?")
                                             .arg(QFileInfo(p).lastModified().toString()));
    if (r == QMessageBox::Yes) recoverAutosave();
    else QFile::remove(p);
}

bool MainWindow::recoverAutosave() {
    const QString p = autosavePath();
    return QFileInfo::exists(p) && openProject(p);
}

}  // namespace rt::ui
