#include "ui/steps/load_page.h"

#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

#include "ui/document.h"

namespace rt::ui {

LoadPage::LoadPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(0, title, doc, worker, parent) {
    auto* row = new QHBoxLayout;
    m_source = new QPushButton(tr("Load source…"));
    m_target = new QPushButton(tr("Load target…"));
    connect(m_source, &QPushButton::clicked, this, [this] {
        const QString p = QFileDialog::getOpenFileName(this, tr("Rigged source character"), {}, tr("Characters (*.gltf *.glb *.dae *.fbx *.obj);;All files (*)"));
        if (!p.isEmpty()) emit loadRequested(0, p);
    });
    connect(m_target, &QPushButton::clicked, this, [this] {
        const QString p = QFileDialog::getOpenFileName(this, tr("Static target mesh"), {}, tr("Meshes (*.obj *.gltf *.glb *.dae *.fbx);;All files (*)"));
        if (!p.isEmpty()) emit loadRequested(1, p);
    });
    row->addWidget(m_source);
    row->addWidget(m_target);
    row->addStretch(1);
    addRow(row);
    m_summary = new QLabel(tr("Drop a rigged character on the left view and a static mesh on the right one."));
    addRow(m_summary);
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
