#pragma once
#include <QTreeWidget>

namespace rt {
struct Character;
}
namespace rt::ui {
struct LoadedCharacter;

/// Source or target summary: file, counts, meshes, skeleton tree, clips, import warnings.
/// Selecting a joint emits jointSelected (for the weight heat map).
class CharacterPanel : public QTreeWidget {
    Q_OBJECT
public:
    explicit CharacterPanel(const QString& role, QWidget* parent = nullptr);
    /// `rigged`: the rig transferred onto this character (its skeleton and clips are shown), or null.
    void setCharacter(const LoadedCharacter* c, const QString& extraNote = {}, const Character* rigged = nullptr);
    int jointCount() const { return m_jointCount; }
    /// Hides the joints that drive no vertex (and whose descendants drive none): props, weapons, helpers.
    void setPropJointsHidden(bool hidden);

signals:
    void jointSelected(int joint);

private:
    QString m_role;
    int m_jointCount = 0;
    bool m_hideProps = false;
};

}  // namespace rt::ui
