#include "ui/help_text.h"

#include <QAction>
#include <QStringList>
#include <map>

namespace rt::ui {

QString shortcutsText(const QList<QAction*>& actions) {
    QStringList lines{
        QObject::tr("Mouse in a view"),
        QObject::tr("  click                 pick a candidate (step 3: pair it)"),
        QObject::tr("  Ctrl+click            pick any vertex"),
        QObject::tr("  M, then click         move the selected pair's marker (move mode; M again ends it)"),
        QObject::tr("  Alt+click             move the selected pair's marker (where the window manager leaves Alt to the app)"),
        QObject::tr("  Shift+click           a bone: show its joint's weights"),
        QObject::tr("  Ctrl+Shift+click      step 5: place the chosen joint inside the limb"),
        QObject::tr("  left drag / middle drag / wheel   orbit / pan / zoom"),
        QObject::tr("Keys in a view: arrows orbit, Shift+arrows pan, +/- zoom, R reset, F/S/T front/side/top, W wireframe"),
        QString(),
        QObject::tr("Keyboard"),
    };
    std::map<QString, QString> keys;  // menu text → shortcut, sorted and without duplicates
    for (const QAction* a : actions) {
        if (a->shortcut().isEmpty() || a->text().isEmpty()) continue;
        QString text = a->text();
        text.remove('&');
        keys[text] = a->shortcut().toString(QKeySequence::NativeText);
    }
    for (const auto& [text, key] : keys) lines << QString("  %1%2").arg(key, -22).arg(text);
    return lines.join('\n');
}

}  // namespace rt::ui
