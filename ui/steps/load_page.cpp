#include "ui/steps/load_page.h"

#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

#include "ui/document.h"
#include "ui/steps/page_widgets.h"

namespace rt::ui {

LoadPage::LoadPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(0, title, doc, worker, parent) {
    auto* source = new QPushButton(tr("Load source…"));
    auto* target = new QPushButton(tr("Load target…"));
    connect(source, &QPushButton::clicked, this, [this] { chooseFile(0); });
    connect(target, &QPushButton::clicked, this, [this] { chooseFile(1); });
    addRow(widgetRow({source, target}));
    m_summary = new QLabel(tr("Drop a rigged character on the left view and a static mesh on the right one."));
    addRow(m_summary);
}

void LoadPage::chooseFile(int side) {
    const QString p =
        side == 0 ? QFileDialog::getOpenFileName(this, tr("Rigged source character"), {},
                                                 tr("Characters (*.gltf *.glb *.dae *.fbx *.obj);;All files (*)"))
                  : QFileDialog::getOpenFileName(this, tr("Static target mesh"), {},
                                                 tr("Meshes (*.obj *.gltf *.glb *.dae *.fbx);;All files (*)"));
    if (!p.isEmpty()) emit loadRequested(side, p);
}

void LoadPage::refresh() {
    const LoadedCharacter* s = m_doc->source();
    const LoadedCharacter* t = m_doc->target();
    const QString source = s ? tr("%1 (%2 welded vertices, %3 joints, %4 clips)")
                                   .arg(QString::fromStdString(s->path)).arg(s->welded.mesh.vertexCount())
                                   .arg(s->character.skeleton.jointCount()).arg(s->character.animations.size())
                             : tr("not loaded");
    const QString target = t ? tr("%1 (%2 welded vertices)").arg(QString::fromStdString(t->path)).arg(t->welded.mesh.vertexCount())
                             : tr("not loaded");
    m_summary->setText(tr("Source: %1\nTarget: %2").arg(source, target));
}

}  // namespace rt::ui
