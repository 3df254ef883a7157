#pragma once
// Help ▸ Keyboard and mouse: the bindings as text.
#include <QList>
#include <QString>

class QAction;

namespace rt::ui {

/// The mouse bindings of the views, then every action in `actions` that has a shortcut ("M  Move markers"),
/// one a line, sorted by their menu text.
QString shortcutsText(const QList<QAction*>& actions);

}  // namespace rt::ui
