#include "ui/panels/character_panel.h"

#include <QFileInfo>
#include <QHeaderView>
#include <functional>
#include <map>

#include "ui/document.h"

namespace rt::ui {

CharacterPanel::CharacterPanel(const QString& role, QWidget* parent) : QTreeWidget(parent), m_role(role) {
    setColumnCount(2);
    setHeaderLabels({tr("Item"), tr("Value")});
    header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    setCharacter(nullptr);
    connect(this, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* it) {
        if (it && it->data(0, Qt::UserRole + 1).toBool()) emit jointSelected(it->data(0, Qt::UserRole).toInt());
    });
}

void CharacterPanel::setCharacter(const LoadedCharacter* lc, const QString& extraNote, const Character* rigged) {
    clear();
    m_jointCount = 0;
    if (!lc) {
        addTopLevelItem(new QTreeWidgetItem(QStringList{tr("No %1 loaded").arg(m_role), tr("File ▸ Load %1, or drop a file").arg(m_role)}));
        return;
    }
    const Character& c = lc->character;
    const Character& rig = rigged ? *rigged : c;  // the skeleton and clips shown
    auto add = [this](QTreeWidgetItem* parent, const QString& a, const QString& b) {
        auto* it = new QTreeWidgetItem(QStringList{a, b});
        if (parent) parent->addChild(it); else addTopLevelItem(it);
        return it;
    };
    add(nullptr, tr("File"), QFileInfo(QString::fromStdString(lc->path)).fileName())->setToolTip(1, QString::fromStdString(lc->path));
    add(nullptr, tr("Vertices"), tr("%1 (%2 welded)").arg(c.vertexCount()).arg(lc->welded.mesh.vertexCount()));
    add(nullptr, tr("Triangles"), QString::number(c.faceCount()));
    add(nullptr, tr("Load time"), tr("%1 ms").arg(lc->loadMs, 0, 'f', 0));
    auto* meshes = add(nullptr, tr("Meshes"), QString::number(c.meshes.size()));
    for (const auto& m : c.meshes)
        add(meshes, QString::fromStdString(m.name.empty() ? std::string("(unnamed)") : m.name),
            tr("%1 v, %2 f%3").arg(m.vertexCount()).arg(m.faceCount()).arg(m.skin.isEmpty() ? "" : ", skinned"));
    auto* skel = add(nullptr, tr("Skeleton"), rig.skeleton.isEmpty() ? tr("none") : tr("%1 joints").arg(rig.skeleton.jointCount()));
    if (rigged) skel->setToolTip(1, tr("transferred from the source"));
    std::map<int, QTreeWidgetItem*> items;
    std::vector<char> drives(rig.skeleton.jointCount(), 0);  // the joint has weight on some vertex
    for (const Mesh& m : rig.meshes)
        for (const auto& list : m.skin.weights)
            for (const Influence& inf : list)
                if (inf.joint >= 0 && inf.joint < rig.skeleton.jointCount() && inf.weight > 0) drives[inf.joint] = 1;
    for (int j = 0; j < rig.skeleton.jointCount(); ++j) {
        const auto& jt = rig.skeleton.joints[j];
        QTreeWidgetItem* parent = jt.parent >= 0 && items.count(jt.parent) ? items[jt.parent] : skel;
        auto* it = add(parent, QString::fromStdString(jt.name), QString("#%1").arg(j));
        it->setData(0, Qt::UserRole, j);
        it->setData(0, Qt::UserRole + 1, true);
        it->setData(0, Qt::UserRole + 2, bool(drives[j]));
        items[j] = it;
    }
    m_jointCount = rig.skeleton.jointCount();
    auto* clips = add(nullptr, tr("Clips"), QString::number(rig.animations.size()));
    for (const auto& a : rig.animations)
        add(clips, QString::fromStdString(a.name), tr("%1 s, %2 tracks").arg(a.duration, 0, 'f', 2).arg(a.tracks.size()));
    auto* warn = add(nullptr, tr("Import warnings"), QString::number(c.warnings.size()));
    for (const auto& w : c.warnings) add(warn, QString(), QString::fromStdString(w));
    if (!extraNote.isEmpty()) add(nullptr, tr("Note"), extraNote);
    if (rig.skeleton.jointCount() < 60) skel->setExpanded(true);
    setPropJointsHidden(m_hideProps);
}

void CharacterPanel::setPropJointsHidden(bool hidden) {
    m_hideProps = hidden;
    // A joint goes when it drives nothing and none of its (shown) descendants does.
    std::function<bool(QTreeWidgetItem*)> visit = [&](QTreeWidgetItem* it) {
        bool anyChild = false;
        for (int i = 0; i < it->childCount(); ++i) anyChild = visit(it->child(i)) || anyChild;
        const bool isJoint = it->data(0, Qt::UserRole + 1).toBool();
        const bool keep = !isJoint || anyChild || it->data(0, Qt::UserRole + 2).toBool();
        it->setHidden(hidden && !keep);
        return keep;
    };
    for (int i = 0; i < topLevelItemCount(); ++i) visit(topLevelItem(i));
}

}  // namespace rt::ui
